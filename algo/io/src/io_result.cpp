// Message formatting shared by the rgbdflow_io readers.
#include "rgbdflow/io/io_result.hpp"

namespace rgbdflow::io {

std::string where(const std::string& path, int line, const std::string& message) {
  if (line > 0) return path + ":" + std::to_string(line) + ": " + message;
  return path + ": " + message;
}

}  // namespace rgbdflow::io
