// Line parsing helpers shared by the text readers of rgbdflow_io (internal).
#pragma once

#include <string>
#include <vector>

namespace rgbdflow::io {

/// Fields of a line, separated by spaces, tabs or commas (like the TUM scripts).
std::vector<std::string> split_fields(const std::string& line);
/// Strict: the whole string is one finite number.
bool parse_double(const std::string& s, double& v);
/// Empty, whitespace only, or a '#' comment.
bool is_blank_or_comment(const std::string& line);

}  // namespace rgbdflow::io
