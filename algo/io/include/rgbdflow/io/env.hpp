// Environment expansion of paths given in graph files.
#pragma once

#include <string>

namespace rgbdflow::io {

/// "${HOME}/x" -> the value of HOME + "/x"; "${DATA:-/fallback}/x" -> DATA's value, or
/// "/fallback" when DATA is unset or empty. An unset variable without a fallback
/// expands to nothing; a "${" without its "}" is kept as written.
std::string expand_env(const std::string& text);

}  // namespace rgbdflow::io
