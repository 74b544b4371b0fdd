// Point clouds and triangle meshes. Header-only, Eigen only.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace rgbdflow {

/// A point cloud in a named frame, optionally coloured and with normals.
struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;             ///< empty or same size as points
  std::vector<std::array<std::uint8_t, 3>> colors;  ///< RGB; empty or same size
  std::string frame = "world";
};

/// A triangle mesh (indexed), e.g. from the TSDF map.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<std::array<std::uint8_t, 3>> colors;  ///< per vertex; may be empty
};

}  // namespace rgbdflow
