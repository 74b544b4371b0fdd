// libFuzzer target: TUM RGB-D text parsing. The input is one list file; it is read
// as rgb.txt / depth.txt (read_tum_list), as a trajectory / groundtruth.txt
// (read_tum_trajectory), and as all three files of a dataset directory opened by
// TumReader (association, ground-truth interpolation; images are not loaded).
// Any outcome but a failed IoResult or success is a finding.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "rgbdflow/io/trajectory.hpp"
#include "rgbdflow/io/tum_dataset.hpp"

namespace {

const std::string& dir() {
  static const std::string d = [] {
    std::string tmpl = (std::filesystem::temp_directory_path() / "rgbdflow_fuzz_tum_XXXXXX").string();
    return std::string(::mkdtemp(tmpl.data()));
  }();
  return d;
}

void write(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 256 * 1024) return -1;
  const std::string d = dir();
  for (const char* name : {"/rgb.txt", "/depth.txt", "/groundtruth.txt"}) write(d + name, data, size);
  (void)rgbdflow::io::read_tum_list(d + "/rgb.txt");
  (void)rgbdflow::io::read_tum_list(d + "/rgb.txt", /*skip_malformed=*/true);
  (void)rgbdflow::io::read_tum_trajectory(d + "/groundtruth.txt");
  rgbdflow::io::TumOptions o;
  o.preset = "fr1";
  rgbdflow::io::TumReader reader;
  (void)reader.open(d, o);
  o.skip_malformed = true;
  rgbdflow::io::TumReader tolerant;
  (void)tolerant.open(d, o);
  return 0;
}
