// The YAML front end of the loader (internal header): places of YAML nodes as
// SourceLocs, YAML 1.2 core-schema scalars, the JSON document the schema checks (with a
// path -> place map), limits on what aliases expand to, and owned node keys as
// ConfigValues.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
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

/// Mark of a value; a null value (`key:` alone) carries the next token's, so the key's is used.
YAML::Mark value_mark(const YAML::Node& key, const YAML::Node& value);

struct Scalar {
  enum Kind { kNull, kBool, kInt, kDouble, kString } kind = kNull;
  bool b = false;
  std::int64_t i = 0;
  double d = 0;
  std::string s;
};
/// YAML 1.2 core schema resolution of a plain scalar; a quoted one is a string.
Scalar classify(const YAML::Node& n);
// These accept an undefined node (a missing key) and say no.
bool is_string(const YAML::Node& n);
std::optional<std::int64_t> as_int(const YAML::Node& n);
std::optional<double> as_number(const YAML::Node& n);
/// "a string 'x'", "an int 5", "a mapping"... for the "got ..." part of a message.
std::string describe_yaml(const YAML::Node& n);

/// Throws GraphError at the first node past the size or depth limit (aliases expanded).
void check_yaml_limits(const YAML::Node& root, const std::string& file);

struct PathMarks {
  YAML::Mark key;    ///< of the mapping key naming this element (null for the root and list items)
  YAML::Mark value;  ///< of the value
  bool has_key = false;
};
/// The document as JSON for the schema check; duplicate keys, non-scalar keys and
/// malformed UTF-8 are reported (and left out).
json to_json(const YAML::Node& root, std::map<Path, PathMarks>& marks, Diagnostics& diags);

/// A value under an owned node key, with its places.
ConfigValue to_config(const YAML::Node& value, const Diagnostics& diags, const YAML::Node* key = nullptr);

}  // namespace rgbdflow::detail
