// Environment expansion of paths.
#include "rgbdflow/io/env.hpp"

#include <cstdlib>

namespace rgbdflow::io {

std::string expand_env(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::size_t close = s.find('}', i);
    if (s.compare(i, 2, "${") != 0 || close == std::string::npos) {
      out += s[i];
      continue;
    }
    std::string body = s.substr(i + 2, close - i - 2), fallback;
    if (const auto d = body.find(":-"); d != std::string::npos) {
      fallback = body.substr(d + 2);
      body = body.substr(0, d);
    }
    const char* v = std::getenv(body.c_str());
    out += (v && *v) ? std::string(v) : fallback;
    i = close;
  }
  return out;
}

}  // namespace rgbdflow::io
