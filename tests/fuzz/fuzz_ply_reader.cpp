// libFuzzer target: the PLY reader (binary little-endian and ASCII, any scalar
// types, extra elements, polygons). Any outcome but a failed IoResult or a
// consistent result is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "rgbdflow/io/ply.hpp"

namespace {

const std::string& path() {
  static const std::string p = [] {
    std::string tmpl = (std::filesystem::temp_directory_path() / "rgbdflow_fuzz_ply_XXXXXX").string();
    return std::string(::mkdtemp(tmpl.data())) + "/in.ply";
  }();
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 1024 * 1024) return -1;
  std::ofstream(path(), std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  const rgbdflow::io::PlyReadResult r = rgbdflow::io::read_ply(path());
  if (!r) return 0;
  // A successful read is consistent: every face index names a vertex.
  const auto n = static_cast<int>(r.mesh.vertices.size());
  for (const auto& t : r.mesh.triangles)
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= n) std::abort();
  if (!r.cloud.normals.empty() && r.cloud.normals.size() != r.cloud.points.size()) std::abort();
  if (!r.cloud.colors.empty() && r.cloud.colors.size() != r.cloud.points.size()) std::abort();
  return 0;
}
