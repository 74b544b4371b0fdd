// Result of a file operation in rgbdflow_io: data problems (missing file, malformed
// line) come back here with a message naming the file and line; nothing throws.
#pragma once

#include <string>
#include <vector>

namespace rgbdflow::io {

struct IoResult {
  bool ok = true;
  std::string error;                  ///< "path:line: what was expected", when !ok
  std::vector<std::string> warnings;  ///< problems that were skipped (skip mode)

  explicit operator bool() const { return ok; }
  static IoResult failure(std::string message) { return {false, std::move(message), {}}; }
};

/// "path:line: message" (line omitted when 0).
std::string where(const std::string& path, int line, const std::string& message);

}  // namespace rgbdflow::io
