// Writes the generated seed inputs of the PLY fuzzer into a directory: binary
// clouds (plain, with normals and colours) and meshes written by the real writer.
#include <cstdio>
#include <string>

#include "rgbdflow/io/ply.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  rgbdflow::PointCloud plain, full;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3f p(0.1f * static_cast<float>(i), 0.2f, 1.0f - 0.05f * static_cast<float>(i));
    plain.points.push_back(p);
    full.points.push_back(p);
    full.normals.emplace_back(0.f, 0.f, 1.f);
    full.colors.push_back({static_cast<std::uint8_t>(40 * i), 128, 255});
  }
  rgbdflow::TriangleMesh mesh;
  mesh.vertices.emplace_back(0.f, 0.f, 0.f);
  mesh.vertices.emplace_back(1.f, 0.f, 0.f);
  mesh.vertices.emplace_back(0.f, 1.f, 0.f);
  mesh.vertices.emplace_back(1.f, 1.f, 0.f);
  mesh.triangles.emplace_back(0, 1, 2);
  mesh.triangles.emplace_back(1, 3, 2);
  rgbdflow::TriangleMesh coloured = mesh;
  coloured.colors = {{{255, 0, 0}}, {{0, 255, 0}}, {{0, 0, 255}}, {{9, 9, 9}}};
  int failures = 0;
  failures += !rgbdflow::io::write_ply(dir + "/gen-cloud.ply", plain);
  failures += !rgbdflow::io::write_ply(dir + "/gen-cloud-normals-colours.ply", full);
  failures += !rgbdflow::io::write_ply(dir + "/gen-mesh.ply", mesh);
  failures += !rgbdflow::io::write_ply(dir + "/gen-mesh-colours.ply", coloured);
  return failures == 0 ? 0 : 1;
}
