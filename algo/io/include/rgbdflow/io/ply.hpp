// Binary little-endian PLY for point clouds (x y z [nx ny nz] [red green blue]) and
// triangle meshes (vertices with area-weighted vertex normals [colours] + faces). The reader also accepts
// ASCII PLY, any scalar property types, extra properties/elements (skipped) and polygons (triangulated as
// fans).
#pragma once

#include <string>

#include "rgbdflow/io/io_result.hpp"
#include "rgbdflow/types/rgbd.hpp"

namespace rgbdflow::io {

IoResult write_ply(const std::string& path, const PointCloud& cloud);
IoResult write_ply(const std::string& path, const TriangleMesh& mesh);

struct PlyReadResult : IoResult {
  PointCloud cloud;   ///< every vertex (with normals/colours when present)
  TriangleMesh mesh;  ///< same vertices plus faces; triangles empty for a cloud
  bool has_faces = false;
};
PlyReadResult read_ply(const std::string& path);

/// Appends `cloud` to `into` so that one file can hold several clouds: an attribute
/// only one side has is filled on the other (normal 0, colour grey 128).
void append_cloud(PointCloud& into, const PointCloud& cloud);

}  // namespace rgbdflow::io
