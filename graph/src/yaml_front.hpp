// The YAML front end of the loader (internal header): places of YAML nodes as
// SourceLocs, limits on what aliases expand to, and the
// Document every later check reads: the JSON the schema checks, with the place, the
// text and the key order of each element.
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rgbdflow/graph/error.hpp"
#include "rgbdflow/graph/extension.hpp"

namespace rgbdflow::detail {

using json = nlohmann::json;
using Path = std::vector<std::string>;

/// Collects the diagnostics of one file.
class Diagnostics {
 public:
  explicit Diagnostics(std::string file) : file_(std::move(file)) {}
  [[nodiscard]] SourceLoc loc(const YAML::Mark& m, int col_offset = 0) const;
  void error(const YAML::Mark& m, std::string message, int col_offset = 0) {
    list_.push_back({loc(m, col_offset), std::move(message)});
  }
  void error(SourceLoc l, std::string message) { list_.push_back({std::move(l), std::move(message)}); }
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] std::vector<Diagnostic>& list() { return list_; }

 private:
  std::string file_;
  std::vector<Diagnostic> list_;
};

std::string join(const std::vector<std::string>& items, const char* sep = ", ");
/// " (did you mean 'x'?)" or "".
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

struct PathMarks {
  YAML::Mark key;    ///< of the mapping key naming this element (null for the root and list items)
  YAML::Mark value;  ///< of the value
  bool has_key = false;
  std::string text;               ///< a scalar's text as written
  bool quoted = false;            ///< a quoted scalar: its text starts one column after `value`
  std::vector<std::string> keys;  ///< a mapping's keys in file order
};

/// A graph document: its JSON value and, for each element (by path), where it is.
struct Document {
  json value;
  std::map<Path, PathMarks> marks;

  /// The element at `path`, or nullptr.
  [[nodiscard]] const json* at(const Path& path) const;
  /// Where the element at `path` is: its key's place when `key` and it has one, else its value's.
  [[nodiscard]] YAML::Mark mark(const Path& path, bool key = true) const;
  /// The keys of the mapping at `path` in file order (none when it is not a mapping).
  [[nodiscard]] const std::vector<std::string>& keys(const Path& path) const;
  /// "a string 'x'", "an int 5" (as written), "a mapping"... for the "got ..." part of a message.
  [[nodiscard]] std::string describe(const Path& path) const;
};

/// The document as JSON for the schema check; duplicate keys, non-scalar keys and
/// malformed UTF-8 are reported (and left out). Throws GraphError at the first node
/// past the size or depth limit (aliases expanded), before it is converted.
Document to_json(const YAML::Node& root, Diagnostics& diags);

/// The value at `path` (under an owned node key), with its places.
ConfigValue to_config(const Document& doc, const Path& path, const Diagnostics& diags);

}  // namespace rgbdflow::detail
