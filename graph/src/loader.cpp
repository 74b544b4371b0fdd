// YAML graph loader: YAML text -> structural check against schemas/graph.schema.json
// (valijson, through nlohmann::json with a path -> YAML mark map) -> semantic checks
// against the registry -> GraphDef. Every problem is collected as a Diagnostic with
// file:line:col; nothing is constructed here.
#include "rgbdflow/graph/loader.hpp"

// GCC 12 reports a false -Wrestrict inside std::string::replace inlined from
// valijson's json_pointer; the location is libstdc++'s, so it is silenced for the TU.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

namespace rgbdflow {

namespace {

using json = nlohmann::json;

constexpr std::size_t kDefaultQueue = 4;
constexpr std::int64_t kMaxQueue = 65536;
constexpr std::int64_t kMaxParallel = 256;
// A graph file is small; these bound what aliases can make of it (`a: &a [*b, *b]`...,
// "billion laughs"): YAML nodes counted with every alias expanded, and nesting depth.
constexpr std::size_t kMaxYamlNodes = 100000;
constexpr std::size_t kMaxYamlDepth = 64;
// Graph and node names: printable identifiers of bounded length (metrics, telemetry, DOT).
constexpr std::size_t kMaxNameLength = 64;

// ---------------------------------------------------------------------------
// Diagnostics

class Diagnostics {
 public:
  explicit Diagnostics(std::string file) : file_(std::move(file)) {}

  [[nodiscard]] SourceLoc loc(const YAML::Mark& m, int col_offset = 0) const {
    SourceLoc l;
    l.file = file_;
    if (!m.is_null() && m.line >= 0) {
      l.line = m.line + 1;
      l.col = m.column + 1 + col_offset;
    }
    return l;
  }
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

std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  const std::string best = closest_match(word, candidates);
  return best.empty() ? std::string() : " (did you mean '" + best + "'?)";
}

std::string join(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string out;
  for (const auto& s : items) {
    if (!out.empty()) out += sep;
    out += s;
  }
  return out;
}

// Mark of a value; null values (`key:` with nothing after it) carry the mark of the
// next token, so the key's mark is used for them.
YAML::Mark value_mark(const YAML::Node& key, const YAML::Node& value) {
  if (!value.IsDefined() || value.IsNull() || value.Mark().is_null()) return key.Mark();
  return value.Mark();
}

// ---------------------------------------------------------------------------
// Scalars: YAML 1.2 core schema resolution of plain scalars; quoted ones are strings.

struct Scalar {
  enum Kind { kNull, kBool, kInt, kDouble, kString } kind = kNull;
  bool b = false;
  std::int64_t i = 0;
  double d = 0;
  std::string s;
};

Scalar classify(const YAML::Node& n) {
  Scalar out;
  if (!n.IsDefined() || n.IsNull()) return out;
  out.s = n.Scalar();
  const std::string& tag = n.Tag();
  if (tag == "!" || tag == "tag:yaml.org,2002:str" || tag == "!!str") {
    out.kind = Scalar::kString;
    return out;
  }
  const std::string& t = out.s;
  static const std::regex kNull("^(~|null|Null|NULL|)$");
  static const std::regex kTrue("^(true|True|TRUE)$");
  static const std::regex kFalse("^(false|False|FALSE)$");
  static const std::regex kInt("^[-+]?[0-9]+$");
  static const std::regex kHex("^0x[0-9a-fA-F]+$");
  static const std::regex kFloat("^[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?$");
  static const std::regex kInf("^[-+]?\\.(inf|Inf|INF)$");
  static const std::regex kNan("^\\.(nan|NaN|NAN)$");
  if (std::regex_match(t, kNull)) {
    out.kind = Scalar::kNull;
  } else if (std::regex_match(t, kTrue) || std::regex_match(t, kFalse)) {
    out.kind = Scalar::kBool;
    out.b = t[0] == 't' || t[0] == 'T';
  } else if (std::regex_match(t, kInt) || std::regex_match(t, kHex)) {
    errno = 0;
    const long long v = std::strtoll(t.c_str(), nullptr, std::regex_match(t, kHex) ? 16 : 10);
    if (errno == ERANGE) {
      out.kind = Scalar::kDouble;
      out.d = std::strtod(t.c_str(), nullptr);
    } else {
      out.kind = Scalar::kInt;
      out.i = v;
    }
  } else if (std::regex_match(t, kFloat)) {
    out.kind = Scalar::kDouble;
    out.d = std::strtod(t.c_str(), nullptr);
  } else if (std::regex_match(t, kInf)) {
    out.kind = Scalar::kDouble;
    out.d = t[0] == '-' ? -HUGE_VAL : HUGE_VAL;
  } else if (std::regex_match(t, kNan)) {
    out.kind = Scalar::kDouble;
    out.d = std::nan("");
  } else {
    out.kind = Scalar::kString;
  }
  return out;
}

bool is_string(const YAML::Node& n) { return n.IsScalar() && classify(n).kind == Scalar::kString; }

std::optional<std::int64_t> as_int(const YAML::Node& n) {
  if (!n.IsScalar()) return std::nullopt;
  const Scalar s = classify(n);
  if (s.kind != Scalar::kInt) return std::nullopt;
  return s.i;
}

std::optional<double> as_number(const YAML::Node& n) {
  if (!n.IsScalar()) return std::nullopt;
  const Scalar s = classify(n);
  if (s.kind == Scalar::kInt) return static_cast<double>(s.i);
  if (s.kind == Scalar::kDouble) return s.d;
  return std::nullopt;
}

// "a string 'x'", "an int 5", "a mapping"... for "got ..." parts of messages.
std::string describe_yaml(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsMap()) return "a mapping";
  if (n.IsSequence()) return "a list";
  const Scalar s = classify(n);
  switch (s.kind) {
    case Scalar::kNull:
      return "nothing";
    case Scalar::kBool:
      return "a bool " + s.s;
    case Scalar::kInt:
      return "an int " + s.s;
    case Scalar::kDouble:
      return "a double " + s.s;
    case Scalar::kString:
      return "a string '" + s.s + "'";
  }
  return "?";
}

// ---------------------------------------------------------------------------
// YAML -> JSON with a path -> mark map, for the schema check.

using Path = std::vector<std::string>;

/// Well-formed UTF-8 (no overlong forms, surrogates or code points above U+10FFFF).
/// The schema validator measures string lengths in code points and reads past the
/// end of a malformed sequence, so malformed text never reaches it.
bool valid_utf8(const std::string& text) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const unsigned char* end = p + text.size();
  while (p < end) {
    const unsigned char c = *p;
    int n = 0;
    std::uint32_t cp = 0;
    if (c < 0x80) {
      ++p;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      n = 1;
      cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2;
      cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3;
      cp = c & 0x07;
    } else {
      return false;
    }
    if (end - p <= n) return false;
    for (int k = 1; k <= n; ++k) {
      if ((p[k] & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (p[k] & 0x3F);
    }
    static constexpr std::uint32_t kMin[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    p += n + 1;
  }
  return true;
}

struct PathMarks {
  YAML::Mark key;    // mark of the mapping key naming this element (null for root / items)
  YAML::Mark value;  // mark of the value
  bool has_key = false;
};

class JsonBuilder {
 public:
  explicit JsonBuilder(Diagnostics& diags) : diags_(diags) {}

  json convert(const YAML::Node& n, Path& path) {
    switch (n.Type()) {
      case YAML::NodeType::Map: {
        json obj = json::object();
        std::map<std::string, YAML::Mark> seen;
        for (auto it = n.begin(); it != n.end(); ++it) {
          if (!it->first.IsScalar()) {
            diags_.error(it->first.Mark(),
                         "a mapping key must be a plain name, got " + describe_yaml(it->first));
            continue;
          }
          const std::string key = it->first.Scalar();
          if (!valid_utf8(key)) {
            diags_.error(it->first.Mark(), "a mapping key is not valid UTF-8 text");
            continue;
          }
          if (auto s = seen.find(key); s != seen.end()) {
            const std::string first = std::to_string(s->second.line + 1);
            if (path.size() == 1 && path[0] == "nodes") {
              diags_.error(it->first.Mark(),
                           "duplicate node name '" + key + "' (first defined at line " + first + ")");
            } else {
              diags_.error(it->first.Mark(), "duplicate key '" + key + "' (first at line " + first + ")");
            }
            continue;
          }
          seen.emplace(key, it->first.Mark());
          path.push_back(key);
          marks_[path] = {it->first.Mark(), value_mark(it->first, it->second), true};
          obj[key] = convert(it->second, path);
          path.pop_back();
        }
        return obj;
      }
      case YAML::NodeType::Sequence: {
        json arr = json::array();
        std::size_t index = 0;
        for (const auto& item : n) {
          path.push_back(std::to_string(index++));
          marks_[path] = {YAML::Mark::null_mark(), item.Mark(), false};
          arr.push_back(convert(item, path));
          path.pop_back();
        }
        return arr;
      }
      case YAML::NodeType::Scalar: {
        const Scalar s = classify(n);
        switch (s.kind) {
          case Scalar::kNull:
            return nullptr;
          case Scalar::kBool:
            return s.b;
          case Scalar::kInt:
            return s.i;
          case Scalar::kDouble:
            return s.d;
          case Scalar::kString:
            if (!valid_utf8(s.s)) {
              diags_.error(n.Mark(), "a string is not valid UTF-8 text");
              return nullptr;
            }
            return s.s;
        }
        return nullptr;
      }
      default:
        return nullptr;
    }
  }

  [[nodiscard]] const std::map<Path, PathMarks>& marks() const { return marks_; }

 private:
  Diagnostics& diags_;
  std::map<Path, PathMarks> marks_;
};

// ---------------------------------------------------------------------------
// The schema: located once, parsed once.

std::string schema_path() {
  if (const char* env = std::getenv("RGBDFLOW_SCHEMA"); env && *env) return env;
#ifdef RGBDFLOW_SCHEMA_FILE
  if (std::ifstream(RGBDFLOW_SCHEMA_FILE).good()) return RGBDFLOW_SCHEMA_FILE;
#endif
#ifdef RGBDFLOW_INSTALL_SCHEMA_FILE
  if (std::ifstream(RGBDFLOW_INSTALL_SCHEMA_FILE).good()) return RGBDFLOW_INSTALL_SCHEMA_FILE;
#endif
  return {};
}

struct LoadedSchema {
  json document;
  valijson::Schema schema;
};

const LoadedSchema& load_schema() {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<LoadedSchema>> cache;
  const std::string path = schema_path();
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(path);
  if (it != cache.end()) return *it->second;
  auto loaded = std::make_unique<LoadedSchema>();
  SourceLoc where{path.empty() ? "graph.schema.json" : path, 0, 0};
  if (path.empty()) {
    std::string looked;
#ifdef RGBDFLOW_SCHEMA_FILE
    looked += std::string(" ") + RGBDFLOW_SCHEMA_FILE;
#endif
#ifdef RGBDFLOW_INSTALL_SCHEMA_FILE
    looked += std::string(" ") + RGBDFLOW_INSTALL_SCHEMA_FILE;
#endif
    throw GraphError({{where, "graph schema not found (set RGBDFLOW_SCHEMA; looked in:" + looked + ")"}});
  }
  std::ifstream in(path);
  if (!in) throw GraphError({{where, "cannot read the graph schema"}});
  try {
    loaded->document = json::parse(in);
    valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
    valijson::adapters::NlohmannJsonAdapter adapter(loaded->document);
    parser.populateSchema(adapter, loaded->schema);
  } catch (const std::exception& e) {
    throw GraphError({{where, std::string("invalid graph schema: ") + e.what()}});
  }
  return *cache.emplace(path, std::move(loaded)).first->second;
}

// The schema node describing `path` (following $ref, properties, additionalProperties,
// patternProperties, items and the branches of oneOf/anyOf/allOf), or nullptr.
const json* resolve_ref(const json& root, const json* node) {
  for (int guard = 0; node && node->is_object() && node->contains("$ref") && guard < 16; ++guard) {
    const std::string ref = (*node)["$ref"].get<std::string>();
    if (ref.rfind("#", 0) != 0) return node;
    try {
      node = &root.at(json::json_pointer(ref.substr(1)));
    } catch (const std::exception&) {
      return nullptr;
    }
  }
  return node;
}

const json* schema_at(const json& root, const json* node, const Path& path, std::size_t i) {
  if (!node) return nullptr;
  if (i == path.size()) return node;
  const json* r = resolve_ref(root, node);
  if (!r || !r->is_object()) return nullptr;
  const std::string& key = path[i];
  if (auto p = r->find("properties"); p != r->end() && p->contains(key)) {
    if (const json* s = schema_at(root, &(*p)[key], path, i + 1)) return s;
  }
  if (auto pp = r->find("patternProperties"); pp != r->end()) {
    for (auto it = pp->begin(); it != pp->end(); ++it) {
      if (std::regex_search(key, std::regex(it.key()))) {
        if (const json* s = schema_at(root, &it.value(), path, i + 1)) return s;
      }
    }
  }
  if (auto ap = r->find("additionalProperties"); ap != r->end() && ap->is_object()) {
    if (const json* s = schema_at(root, &*ap, path, i + 1)) return s;
  }
  if (auto items = r->find("items"); items != r->end() && items->is_object() && !key.empty() &&
                                     std::isdigit(static_cast<unsigned char>(key[0]))) {
    if (const json* s = schema_at(root, &*items, path, i + 1)) return s;
  }
  for (const char* combo : {"oneOf", "anyOf", "allOf"}) {
    if (auto c = r->find(combo); c != r->end() && c->is_array()) {
      for (const auto& branch : *c) {
        if (const json* s = schema_at(root, &branch, path, i)) {
          if (s != &branch || i < path.size()) return s;
        }
      }
    }
  }
  return nullptr;
}

std::string schema_expectation(const json& root, const json* node) {
  if (!node) return "something else";
  if (node->contains("description")) return (*node)["description"].get<std::string>();
  const json* r = resolve_ref(root, node);
  if (r && r->contains("description")) return (*r)["description"].get<std::string>();
  if (r && r->contains("enum")) {
    std::vector<std::string> v;
    for (const auto& e : (*r)["enum"]) v.push_back(e.is_string() ? e.get<std::string>() : e.dump());
    return "one of " + join(v);
  }
  if (r && r->contains("type")) return "a value of type " + (*r)["type"].dump();
  return "something else";
}

std::set<std::string> schema_property_names(const json& root, const json* node) {
  std::set<std::string> names;
  const json* r = resolve_ref(root, node);
  if (!r || !r->is_object()) return names;
  if (auto p = r->find("properties"); p != r->end()) {
    for (auto it = p->begin(); it != p->end(); ++it) names.insert(it.key());
  }
  for (const char* combo : {"oneOf", "anyOf"}) {
    if (auto c = r->find(combo); c != r->end()) {
      for (const auto& branch : *c) {
        auto sub = schema_property_names(root, &branch);
        names.insert(sub.begin(), sub.end());
      }
    }
  }
  return names;
}

std::string describe_json(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "nothing";
    case json::value_t::object:
      return v.empty() ? "an empty mapping" : "a mapping";
    case json::value_t::array:
      return "a list";
    case json::value_t::string:
      return "a string '" + v.get<std::string>() + "'";
    case json::value_t::boolean:
      return std::string("a bool ") + (v.get<bool>() ? "true" : "false");
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "an int " + v.dump();
    case json::value_t::number_float:
      return "a double " + v.dump();
    default:
      return v.dump();
  }
}

std::string dotted(const Path& path) {
  if (path.empty()) return "the graph file";
  std::string out;
  for (const auto& p : path) {
    if (!out.empty()) out += '.';
    out += p;
  }
  return "'" + out + "'";
}

std::string quoted_tail(const std::string& description) {
  // valijson puts the offending property name last, in single quotes.
  const auto end = description.rfind('\'');
  if (end == std::string::npos || end == 0) return {};
  const auto begin = description.rfind('\'', end - 1);
  if (begin == std::string::npos) return {};
  return description.substr(begin + 1, end - begin - 1);
}

// Structural check. Reports the deepest errors, each at the offending value (or key),
// with what the schema expected there.
void check_schema(const json& doc, const std::map<Path, PathMarks>& marks, Diagnostics& diags) {
  const LoadedSchema& loaded = load_schema();
  valijson::Validator validator;
  valijson::ValidationResults results;
  valijson::adapters::NlohmannJsonAdapter target(doc);
  if (validator.validate(loaded.schema, target, &results)) return;

  struct Err {
    Path path;
    std::string description;
  };
  std::vector<Err> errors;
  valijson::ValidationResults::Error e;
  while (results.popError(e)) {
    Err err;
    for (const auto& c : e.context) {
      if (c == "<root>") continue;
      std::string part = c;
      if (part.size() >= 2 && part.front() == '[' && part.back() == ']')
        part = part.substr(1, part.size() - 2);
      err.path.push_back(part);
    }
    err.description = e.description;
    errors.push_back(std::move(err));
  }
  auto is_required = [](const Err& x) { return x.description.rfind("Missing required property", 0) == 0; };
  auto is_unknown = [](const Err& x) { return x.description.rfind("Object contains a property", 0) == 0; };
  auto is_special = [&](const Err& x) { return is_required(x) || is_unknown(x); };
  auto strict_prefix = [](const Path& a, const Path& b) {
    return a.size() < b.size() && std::equal(a.begin(), a.end(), b.begin());
  };
  auto mark_of = [&](const Path& p, bool prefer_key) {
    auto it = marks.find(p);
    if (it == marks.end()) return YAML::Mark::null_mark();
    return prefer_key && it->second.has_key ? it->second.key : it->second.value;
  };
  auto value_at = [&](const Path& p) -> const json* {
    const json* v = &doc;
    for (const auto& k : p) {
      if (v->is_object() && v->contains(k)) {
        v = &(*v)[k];
      } else if (v->is_array()) {
        const std::size_t idx = std::strtoul(k.c_str(), nullptr, 10);
        if (idx >= v->size()) return nullptr;
        v = &(*v)[idx];
      } else {
        return nullptr;
      }
    }
    return v;
  };

  std::set<std::pair<Path, std::string>> reported;
  std::set<Path> generic_done;
  for (const auto& err : errors) {
    const json* here = schema_at(loaded.document, &loaded.document, err.path, 0);
    if (is_required(err)) {
      const std::string key = quoted_tail(err.description);
      if (!reported.insert({err.path, "required:" + key}).second) continue;
      const YAML::Mark m = mark_of(err.path, true);
      std::string msg = err.path.empty() ? "missing required key '" + key + "'"
                                         : dotted(err.path) + " is missing required key '" + key + "'";
      const json* ks = schema_at(
          loaded.document, &loaded.document,
          [&] {
            Path p = err.path;
            p.push_back(key);
            return p;
          }(),
          0);
      if (ks) msg += " (" + schema_expectation(loaded.document, ks) + ")";
      if (err.path.empty()) {
        SourceLoc l{diags.file(), 1, 1};
        diags.error(l, msg);
      } else {
        diags.error(m, msg);
      }
      continue;
    }
    if (is_unknown(err)) {
      const std::string key = quoted_tail(err.description);
      if (!reported.insert({err.path, "unknown:" + key}).second) continue;
      Path p = err.path;
      p.push_back(key);
      const auto names = schema_property_names(loaded.document, here);
      const std::vector<std::string> valid(names.begin(), names.end());
      std::string msg = "unknown key '" + key + "'" + (err.path.empty() ? "" : " in " + dotted(err.path)) +
                        did_you_mean(key, valid);
      if (!valid.empty()) msg += "; expected one of: " + join(valid);
      diags.error(mark_of(p, true), msg);
      continue;
    }
    // Generic: only the deepest, and not where a special error explains the same place.
    bool deeper = false;
    for (const auto& other : errors) {
      if (strict_prefix(err.path, other.path) || (other.path == err.path && is_special(other))) {
        deeper = true;
        break;
      }
    }
    if (deeper || !generic_done.insert(err.path).second) continue;
    const json* v = value_at(err.path);
    std::string msg = dotted(err.path) + ": expected " + schema_expectation(loaded.document, here);
    if (v) msg += ", got " + describe_json(*v);
    diags.error(mark_of(err.path, false), msg);
  }
}

// ---------------------------------------------------------------------------
// Semantic pass.

// Why `name` is not a valid graph or node name, or "".
std::string name_problem(const std::string& name) {
  static const std::regex kName("^[A-Za-z_][A-Za-z0-9_-]*$");
  if (name.size() > kMaxNameLength)
    return "longer than " + std::to_string(kMaxNameLength) + " characters (" + std::to_string(name.size()) +
           ")";
  if (!std::regex_match(name, kName))
    return "expected letters, digits, '_' or '-', starting with a letter or '_' (at most " +
           std::to_string(kMaxNameLength) + " characters)";
  return {};
}

// `s` for a message: control characters escaped, cut after 40 characters.
std::string printable(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < 40; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (s.size() > 40) out += "...";
  return out;
}

struct OverrideEntry {
  std::string param;
  YAML::Node value;
  SourceLoc loc;
  bool used = false;
};

struct InputRef {
  std::string port;
  YAML::Node port_key;
  std::string from;
  YAML::Node from_node;
  YAML::Mark from_mark;
  std::optional<std::int64_t> queue;
  YAML::Mark queue_mark;
  std::optional<QueuePolicy> policy;
};

struct NodeEntry {
  std::string name;
  YAML::Node key;
  YAML::Node body;
  std::string type;
  const NodeType* node_type = nullptr;
  bool type_failed = false;  // reported already (plugin error or unknown type)
};

std::optional<QueuePolicy> parse_policy(const std::string& s) {
  if (s == "block") return QueuePolicy::kBlock;
  if (s == "drop_oldest") return QueuePolicy::kDropOldest;
  if (s == "latest") return QueuePolicy::kLatest;
  return std::nullopt;
}

std::optional<AlignBy> parse_align(const std::string& s) {
  if (s == "seq") return AlignBy::kSeq;
  if (s == "stamp") return AlignBy::kStamp;
  if (s == "any") return AlignBy::kAny;
  return std::nullopt;
}

std::string port_list(const std::vector<PortSpec>& ports) {
  std::vector<std::string> items;
  for (const auto& p : ports) items.push_back(p.name + " (" + p.type + ")");
  return join(items);
}

std::vector<std::string> port_names(const std::vector<PortSpec>& ports) {
  std::vector<std::string> names;
  for (const auto& p : ports) names.push_back(p.name);
  return names;
}

// What `spec` expects, in the words of ParamSpec::check().
std::string param_expectation(const ParamSpec& spec) {
  const ParamValue wrong = spec.type == ParamType::kBool ? ParamValue(std::string()) : ParamValue(false);
  std::string e = spec.check(wrong);
  return e.empty() ? std::string("a value of type ") + param_type_name(spec.type) : e;
}

// YAML value -> ParamValue of the spec's type; nullopt (with `got`) when the YAML
// value is not of that type. An int literal is accepted for a double.
std::optional<ParamValue> to_param_value(const ParamSpec& spec, const YAML::Node& n, std::string& got) {
  got = describe_yaml(n);
  if (n.IsSequence()) {
    if (spec.type != ParamType::kDoubleList) return std::nullopt;
    std::vector<double> list;
    for (const auto& item : n) {
      const auto x = as_number(item);
      if (!x) {
        got = "a list containing " + describe_yaml(item);
        return std::nullopt;
      }
      list.push_back(*x);
    }
    return ParamValue(std::move(list));
  }
  if (!n.IsScalar()) return std::nullopt;
  const Scalar s = classify(n);
  switch (spec.type) {
    case ParamType::kBool:
      if (s.kind == Scalar::kBool) return ParamValue(s.b);
      break;
    case ParamType::kInt:
      if (s.kind == Scalar::kInt) return ParamValue(s.i);
      break;
    case ParamType::kDouble:
      if (s.kind == Scalar::kInt) return ParamValue(static_cast<double>(s.i));
      if (s.kind == Scalar::kDouble) return ParamValue(s.d);
      break;
    case ParamType::kString:
      if (s.kind == Scalar::kString) return ParamValue(s.s);
      break;
    case ParamType::kDoubleList:
      break;
  }
  return std::nullopt;
}

class SemanticPass {
 public:
  SemanticPass(const YAML::Node& root, Registry& registry, const LoadOptions& options, Diagnostics& diags,
               std::string file)
      : root_(root), registry_(registry), options_(options), diags_(diags) {
    graph_.file = std::move(file);
  }

  GraphDef run() {
    if (const YAML::Node g = root_["graph"]; g && g.IsScalar()) {
      graph_.name = g.Scalar();
      if (const std::string why = name_problem(graph_.name); !why.empty() && !graph_.name.empty())
        diags_.error(g.Mark(), "bad graph name '" + printable(graph_.name) + "': " + why);
    }
    parse_defaults();
    collect_nodes();
    parse_overrides();
    for (auto& entry : nodes_) {
      if (entry.node_type) build_node(entry);
    }
    for (const auto& [node, list] : overrides_) {
      for (const auto& o : list) {
        if (o.used) continue;
        const NodeEntry* e = find_entry(node);
        if (!e || !e->node_type) continue;
        std::vector<std::string> names;
        for (const auto& p : e->node_type->spec.params()) names.push_back(p.name);
        diags_.error(o.loc, "node '" + node + "' (type " + e->type + ") has no parameter '" + o.param + "'" +
                                did_you_mean(o.param, names) + "; parameters: " + join(names));
      }
    }
    check_required_inputs();
    run_static_checks();
    check_cycles();
    build_extensions();
    return std::move(graph_);
  }

  // NodeSpec::check() of every node whose parameters are valid, on the NodeConfig it
  // would be constructed from; each problem at the parameter's place.
  void run_static_checks() {
    for (const auto& pending : pending_checks_) {
      const NodeEntry& entry = *pending.entry;
      const NodeDef* def = graph_.find_node(entry.name);
      if (!def) continue;
      NodeConfig c;
      c.name = def->name;
      c.type = def->type;
      c.params = def->params;
      for (const auto& e : graph_.edges)
        if (e.to_node == def->name) c.connected_inputs.push_back(e.to_port);
      const std::string who = "node '" + entry.name + "'";
      const ParamErrors found = entry.node_type->spec.check_params(c);
      for (const auto& e : found.list()) {
        auto at = pending.param_loc.find(e.param);
        if (at == pending.param_loc.end()) {  // a default (or no parameter): at the node
          const std::string what = e.param.empty() ? "" : " parameter '" + e.param + "' (its default)";
          diags_.error(entry.key.Mark(), who + what + ": " + e.message);
        } else {
          diags_.error(at->second.first,
                       who + " parameter '" + e.param + "': " + e.message + at->second.second);
        }
      }
    }
  }

 private:
  const NodeEntry* find_entry(const std::string& name) const {
    for (const auto& e : nodes_) {
      if (e.name == name) return &e;
    }
    return nullptr;
  }

  std::vector<std::string> node_names() const {
    std::vector<std::string> names;
    for (const auto& e : nodes_) names.push_back(e.name);
    return names;
  }

  std::optional<std::size_t> check_queue(const YAML::Node& key, const YAML::Node& v,
                                         const std::string& where) {
    const auto q = as_int(v);
    if (!q) return std::nullopt;  // wrong type: the schema reports it
    if (*q < 1 || *q > kMaxQueue) {
      diags_.error(value_mark(key, v), where + "queue size " + std::to_string(*q) +
                                           " is out of range: expected an integer in [1, " +
                                           std::to_string(kMaxQueue) + "] (messages)");
      return std::nullopt;
    }
    return static_cast<std::size_t>(*q);
  }

  std::optional<QueuePolicy> check_policy(const YAML::Node& key, const YAML::Node& v,
                                          const std::string& where) {
    if (!is_string(v)) return std::nullopt;
    auto p = parse_policy(v.Scalar());
    if (!p) {
      diags_.error(value_mark(key, v), where + "bad queue policy '" + v.Scalar() +
                                           "': expected one of block, drop_oldest, latest" +
                                           did_you_mean(v.Scalar(), {"block", "drop_oldest", "latest"}));
    }
    return p;
  }

  void parse_defaults() {
    const YAML::Node d = root_["defaults"];
    if (!d || !d.IsMap()) return;
    for (auto it = d.begin(); it != d.end(); ++it) {
      const std::string k = it->first.Scalar();
      if (k == "queue") {
        if (auto q = check_queue(it->first, it->second, "defaults: ")) default_queue_ = *q;
      } else if (k == "policy") {
        if (auto p = check_policy(it->first, it->second, "defaults: ")) default_policy_ = *p;
      }
    }
  }

  void collect_nodes() {
    const YAML::Node nodes = root_["nodes"];
    if (!nodes || !nodes.IsMap()) return;
    std::set<std::string> seen;
    std::vector<std::string> candidates;
    bool have_candidates = false;
    for (auto it = nodes.begin(); it != nodes.end(); ++it) {
      if (!it->first.IsScalar()) continue;
      NodeEntry entry;
      entry.name = it->first.Scalar();
      entry.key = it->first;
      entry.body = it->second;
      if (!seen.insert(entry.name).second) continue;  // duplicate: reported with the schema pass
      if (const std::string why = name_problem(entry.name); !why.empty()) {
        diags_.error(entry.key.Mark(), "bad node name '" + printable(entry.name) + "': " + why);
      }
      const YAML::Node& body = entry.body;
      const YAML::Node type = body.IsMap() ? body["type"] : YAML::Node();
      if (type && is_string(type)) {
        entry.type = type.Scalar();
        entry.node_type = registry_.find(entry.type);
        if (!entry.node_type && options_.loader) {
          try {
            if (options_.loader->load_node_type(entry.type, registry_))
              entry.node_type = registry_.find(entry.type);
          } catch (const PluginError& e) {
            diags_.error(type.Mark(), "node '" + entry.name + "': cannot load node type '" + entry.type +
                                          "': " + e.what());
            entry.type_failed = true;
          }
        }
        if (!entry.node_type && !entry.type_failed) {
          if (!have_candidates) {
            candidates = registry_.names();
            if (options_.loader) {
              for (auto& n : options_.loader->available_node_types()) candidates.push_back(std::move(n));
            }
            have_candidates = true;
          }
          std::string msg = "node '" + entry.name + "': unknown node type '" + entry.type + "'" +
                            did_you_mean(entry.type, candidates);
          if (options_.loader) {
            msg += "; plugin rgbdflow_node_" + entry.type +
                   ".so not found on the search path: " + join(options_.loader->search_path(), ":");
          }
          diags_.error(type.Mark(), msg);
          entry.type_failed = true;
        }
      } else {
        entry.type_failed = true;  // missing or not a string: the schema reports it
      }
      nodes_.push_back(std::move(entry));
    }
  }

  void parse_overrides() {
    for (const auto& text : options_.overrides) {
      SourceLoc loc{"--set " + text, 0, 0};
      const auto eq = text.find('=');
      const auto dot = text.find('.');
      if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq) {
        diags_.error(loc, "bad override '" + text + "': expected node.param=value");
        continue;
      }
      const std::string node = text.substr(0, dot);
      OverrideEntry o;
      o.param = text.substr(dot + 1, eq - dot - 1);
      o.loc = loc;
      try {
        o.value = YAML::Load(text.substr(eq + 1));
      } catch (const YAML::Exception& e) {
        diags_.error(loc, "bad override value '" + text.substr(eq + 1) + "': " + e.msg);
        continue;
      }
      if (!find_entry(node)) {
        diags_.error(loc, "override of unknown node '" + node + "'" + did_you_mean(node, node_names()));
        continue;
      }
      overrides_[node].push_back(std::move(o));
    }
  }

  void build_node(const NodeEntry& entry) {
    const NodeSpec& spec = entry.node_type->spec;
    NodeDef def;
    def.name = entry.name;
    def.type = entry.type;
    def.loc = diags_.loc(entry.key.Mark());
    const std::string who = "node '" + entry.name + "'";
    const std::string who_typed = who + " (type " + entry.type + ")";

    // Parameters: given values (YAML, then overrides), unknown names, types, ranges, defaults.
    std::map<std::string, ParamValue> values;
    std::vector<std::string> param_names;
    for (const auto& p : spec.params()) param_names.push_back(p.name);
    auto check_value = [&](const ParamSpec& ps, const YAML::Node& v, auto&& report) {
      std::string got;
      auto value = to_param_value(ps, v, got);
      if (!value) {
        report(who + " parameter '" + ps.name + "': expected " + param_expectation(ps) + ", got " + got);
        return;
      }
      if (std::string expected = ps.check(*value); !expected.empty()) {
        report(who + " parameter '" + ps.name + "' is " + param_value_str(*value) + ", expected " + expected);
        return;
      }
      values[ps.name] = std::move(*value);
    };
    const std::size_t errors_before = diags_.list().size();
    std::map<std::string, std::pair<SourceLoc, std::string>> param_loc;  // place, " (from --set)"
    std::map<std::string, OverrideEntry*> overridden;
    if (auto it = overrides_.find(entry.name); it != overrides_.end()) {
      for (auto& o : it->second) {
        if (spec.find_param(o.param)) {
          overridden[o.param] = &o;  // the last override of a name wins
          o.used = true;
        }
      }
    }
    const YAML::Node params = entry.body["params"];
    YAML::Mark params_mark = entry.key.Mark();
    if (params && params.IsMap()) {
      for (auto it = params.begin(); it != params.end(); ++it) {
        if (!it->first.IsScalar()) continue;
        const std::string name = it->first.Scalar();
        const ParamSpec* ps = spec.find_param(name);
        if (!ps) {
          std::string msg = who_typed + " has no parameter '" + name + "'" + did_you_mean(name, param_names);
          msg += param_names.empty() ? "; it takes no parameters" : "; parameters: " + join(param_names);
          diags_.error(it->first.Mark(), msg);
          continue;
        }
        if (overridden.count(name) || values.count(name)) continue;
        const YAML::Mark m = value_mark(it->first, it->second);
        param_loc[name] = {diags_.loc(m), ""};
        check_value(*ps, it->second, [&](std::string msg) { diags_.error(m, std::move(msg)); });
      }
    }
    for (const auto& [name, o] : overridden) {
      const ParamSpec* ps = spec.find_param(name);
      const auto& loc = o->loc;  // clang 14 (the fuzz build) cannot capture structured bindings
      param_loc[name] = {loc, " (from --set)"};
      check_value(*ps, o->value, [&](std::string msg) { diags_.error(loc, msg + " (from --set)"); });
    }
    for (const auto& ps : spec.params()) {
      if (values.count(ps.name)) continue;
      if (ps.default_value) {
        values[ps.name] = *ps.default_value;
      } else if (!overridden.count(ps.name) && !(params && params.IsMap() && params[ps.name])) {
        diags_.error(params_mark, who_typed + " is missing required parameter '" + ps.name + "' (" +
                                      param_expectation(ps) + (ps.doc.empty() ? "" : ": " + ps.doc) + ")");
      }
    }
    def.params = Params(std::move(values));
    // The node type's own static checks run at the end (they see the connected inputs),
    // on values that passed every check above.
    if (diags_.list().size() == errors_before) pending_checks_.push_back({&entry, std::move(param_loc)});

    // parallel: only for stateless types.
    for (auto it = entry.body.begin(); it != entry.body.end(); ++it) {
      if (!it->first.IsScalar()) continue;
      const std::string k = it->first.Scalar();
      const YAML::Mark vm = value_mark(it->first, it->second);
      if (k == "parallel") {
        const auto n = as_int(it->second);
        if (!n) continue;
        if (*n < 1 || *n > kMaxParallel) {
          diags_.error(vm, who + " parallel: " + std::to_string(*n) +
                               " is out of range: expected an integer in [1, " +
                               std::to_string(kMaxParallel) + "]");
        } else if (*n > 1 && !spec.is_stateless()) {
          diags_.error(vm, who_typed + " cannot run 'parallel: " + std::to_string(*n) +
                               "': only stateless node types may run as parallel instances");
        } else {
          def.parallel = static_cast<int>(*n);
        }
      } else if (k == "align") {
        parse_align_value(def, it->first, it->second);
      }
    }

    // Inputs -> edges.
    const YAML::Node inputs = entry.body["inputs"];
    if (inputs && inputs.IsMap()) {
      std::set<std::string> seen;  // a repeated key is reported by the structural pass
      for (auto it = inputs.begin(); it != inputs.end(); ++it) {
        if (!it->first.IsScalar() || !seen.insert(it->first.Scalar()).second) continue;
        build_edge(entry, it->first, it->second);
      }
    }

    // Publish requests.
    const YAML::Node publish = entry.body["publish"];
    if (publish && publish.IsMap()) {
      std::set<std::string> seen;
      for (auto it = publish.begin(); it != publish.end(); ++it) {
        if (!it->first.IsScalar() || !seen.insert(it->first.Scalar()).second) continue;
        const std::string port = it->first.Scalar();
        const PortSpec* out = spec.find_output(port);
        if (!out) {
          std::string msg = who_typed + " cannot publish '" + port + "': no such output" +
                            did_you_mean(port, port_names(spec.outputs()));
          msg += spec.outputs().empty() ? "; it has no outputs" : "; outputs: " + port_list(spec.outputs());
          diags_.error(it->first.Mark(), msg);
          continue;
        }
        PublishRequest req;
        req.node = entry.name;
        req.port = port;
        req.type = out->type;
        req.loc = diags_.loc(it->first.Mark());
        if (is_string(it->second)) {
          req.topic = it->second.Scalar();
        } else if (it->second.IsMap()) {
          for (auto o = it->second.begin(); o != it->second.end(); ++o) {
            if (!o->first.IsScalar() || !o->second.IsScalar()) continue;
            if (o->first.Scalar() == "topic") {
              req.topic = o->second.Scalar();
            } else {
              req.options[o->first.Scalar()] = o->second.Scalar();
              req.option_locs[o->first.Scalar()] = diags_.loc(value_mark(o->first, o->second));
            }
          }
        }
        if (req.topic.empty()) continue;  // the schema reports it
        if (first_publish_mark_.is_null()) first_publish_mark_ = it->first.Mark();
        graph_.publish.push_back(std::move(req));
      }
    }
    graph_.nodes.push_back(std::move(def));
  }

  void parse_align_value(NodeDef& def, const YAML::Node& key, const YAML::Node& v) {
    const std::string who = "node '" + def.name + "' ";
    auto by = [&](const YAML::Node& k, const YAML::Node& s) -> bool {
      if (!is_string(s)) return false;
      auto a = parse_align(s.Scalar());
      if (!a) {
        diags_.error(value_mark(k, s), who + "bad align '" + s.Scalar() + "': expected seq, stamp or any" +
                                           did_you_mean(s.Scalar(), {"seq", "stamp", "any"}));
        return false;
      }
      def.align = *a;
      return true;
    };
    if (v.IsScalar()) {
      by(key, v);
      return;
    }
    if (!v.IsMap()) return;
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (!it->first.IsScalar()) continue;
      if (it->first.Scalar() == "by") {
        by(it->first, it->second);
      } else if (it->first.Scalar() == "tolerance_ms") {
        const auto t = as_number(it->second);
        if (!t) continue;
        if (*t < 0) {
          diags_.error(value_mark(it->first, it->second),
                       who + "align tolerance_ms is negative: expected a duration >= 0 (ms)");
          continue;
        }
        def.align_tolerance_s = *t * 1e-3;
      }
    }
  }

  void build_edge(const NodeEntry& entry, const YAML::Node& key, const YAML::Node& value) {
    const NodeSpec& spec = entry.node_type->spec;
    const std::string port = key.Scalar();
    const std::string who = "node '" + entry.name + "' input '" + port + "'";
    const PortSpec* in = spec.find_input(port);
    if (!in) {
      // The input the user probably meant counts as connected: one typo, one error.
      const std::string meant = closest_match(port, port_names(spec.inputs()));
      if (!meant.empty()) connected_[entry.name].insert(meant);
      std::string msg = "node '" + entry.name + "' (type " + entry.type + ") has no input '" + port + "'" +
                        did_you_mean(port, port_names(spec.inputs()));
      msg += spec.inputs().empty() ? "; it has no inputs" : "; inputs: " + port_list(spec.inputs());
      diags_.error(key.Mark(), msg);
      return;
    }
    EdgeDef edge;
    edge.to_node = entry.name;
    edge.to_port = port;
    edge.queue = default_queue_;
    edge.policy = default_policy_;
    YAML::Node from;
    if (value.IsScalar()) {
      from = value;
    } else if (value.IsMap()) {
      for (auto it = value.begin(); it != value.end(); ++it) {
        if (!it->first.IsScalar()) continue;
        const std::string k = it->first.Scalar();
        if (k == "from") {
          from = it->second;
        } else if (k == "queue") {
          if (auto q = check_queue(it->first, it->second, who + ": ")) edge.queue = *q;
        } else if (k == "policy") {
          if (auto p = check_policy(it->first, it->second, who + ": ")) edge.policy = *p;
        }
      }
    }
    connected_[entry.name].insert(port);    // even if broken: no second "not connected" error
    if (!from || !is_string(from)) return;  // the schema reports it
    const std::string ref = from.Scalar();
    const YAML::Mark m = from.Mark();
    edge.loc = diags_.loc(m);
    const auto dot = ref.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == ref.size()) {
      diags_.error(m, who + ": bad reference '" + ref + "': expected 'node.port'");
      return;
    }
    edge.from_node = ref.substr(0, dot);
    edge.from_port = ref.substr(dot + 1);
    const NodeEntry* src = find_entry(edge.from_node);
    if (!src) {
      diags_.error(
          m, who + ": no node named '" + edge.from_node + "'" + did_you_mean(edge.from_node, node_names()));
      return;
    }
    if (!src->node_type) return;  // its type is unknown: reported there
    const NodeSpec& src_spec = src->node_type->spec;
    const PortSpec* out = src_spec.find_output(edge.from_port);
    // Column of the port part inside the reference (quoted scalars start one later).
    const int port_col = static_cast<int>(dot + 1) + (from.Tag() == "!" ? 1 : 0);
    if (!out) {
      std::string msg = who + ": node '" + edge.from_node + "' (type " + src->type + ") has no output '" +
                        edge.from_port + "'" + did_you_mean(edge.from_port, port_names(src_spec.outputs()));
      msg +=
          src_spec.outputs().empty() ? "; it has no outputs" : "; outputs: " + port_list(src_spec.outputs());
      diags_.error(m, msg, port_col);
      return;
    }
    if (out->type != in->type) {
      diags_.error(m, who + " expects " + in->type + ", '" + ref + "' gives " + out->type);
      return;
    }
    graph_.edges.push_back(std::move(edge));
  }

  void check_required_inputs() {
    for (const auto& entry : nodes_) {
      if (!entry.node_type) continue;
      YAML::Mark where = entry.key.Mark();
      for (auto it = entry.body.begin(); it != entry.body.end(); ++it) {
        if (it->first.IsScalar() && it->first.Scalar() == "inputs") where = it->first.Mark();
      }
      const auto& connected = connected_[entry.name];
      for (const auto& in : entry.node_type->spec.inputs()) {
        if (in.optional || connected.count(in.name)) continue;
        diags_.error(where, "node '" + entry.name + "' (type " + entry.type + ") input '" + in.name +
                                "' is not connected: expected an output of type " + in.type + " (inputs: { " +
                                in.name + ": node.port })");
      }
    }
  }

  void check_cycles() {
    std::map<std::string, std::size_t> index;
    for (std::size_t i = 0; i < graph_.nodes.size(); ++i) index[graph_.nodes[i].name] = i;
    std::vector<std::vector<const EdgeDef*>> out(graph_.nodes.size());
    for (const auto& e : graph_.edges) {
      auto f = index.find(e.from_node);
      auto t = index.find(e.to_node);
      if (f != index.end() && t != index.end()) out[f->second].push_back(&e);
    }
    enum Color { kWhite, kGray, kBlack };
    std::vector<Color> color(graph_.nodes.size(), kWhite);
    std::vector<std::size_t> stack;
    std::function<void(std::size_t)> visit = [&](std::size_t u) {
      color[u] = kGray;
      stack.push_back(u);
      for (const EdgeDef* e : out[u]) {
        const std::size_t v = index[e->to_node];
        if (color[v] == kGray) {
          std::string path;
          auto start = std::find(stack.begin(), stack.end(), v);
          for (auto it = start; it != stack.end(); ++it) path += graph_.nodes[*it].name + " -> ";
          path += graph_.nodes[v].name;
          diags_.error(e->loc, "cycle in the graph: " + path + " (edge " + e->from_node + "." + e->from_port +
                                   " -> " + e->to_node + "." + e->to_port + " closes it)");
        } else if (color[v] == kWhite) {
          visit(v);
        }
      }
      stack.pop_back();
      color[u] = kBlack;
    };
    for (std::size_t i = 0; i < graph_.nodes.size(); ++i) {
      if (color[i] == kWhite) visit(i);
    }
  }

  void add_extension(const std::string& name, ExtensionContext ctx, const YAML::Mark& m) {
    ctx.graph_name = graph_.name;
    ctx.graph_file = graph_.file;
    ctx.loc = diags_.loc(m);
    if (!registry_.find_extension(name) && options_.loader) {
      try {
        options_.loader->load_extension(name, registry_);
      } catch (const PluginError& e) {
        diags_.error(m, "cannot load extension '" + name + "': " + e.what());
        return;
      }
    }
    if (!registry_.find_extension(name)) {
      std::string msg = "unknown extension '" + name + "'" + did_you_mean(name, registry_.extension_names());
      if (options_.loader) {
        msg += "; plugin rgbdflow_ext_" + name +
               ".so not found on the search path: " + join(options_.loader->search_path(), ":");
      }
      diags_.error(m, msg);
      return;
    }
    graph_.extensions[name] = std::move(ctx);
  }

  void build_extensions() {
    const YAML::Node ext = root_["extensions"];
    if (ext && ext.IsMap()) {
      for (auto it = ext.begin(); it != ext.end(); ++it) {
        if (!it->first.IsScalar()) continue;
        const std::string name = it->first.Scalar();
        if (graph_.extensions.count(name)) continue;  // duplicate: reported by the schema pass
        ExtensionContext ctx;
        if (it->second.IsMap()) {
          for (auto o = it->second.begin(); o != it->second.end(); ++o) {
            if (o->first.IsScalar() && o->second.IsScalar()) {
              ctx.options[o->first.Scalar()] = o->second.Scalar();
              ctx.option_locs[o->first.Scalar()] = diags_.loc(value_mark(o->first, o->second));
            }
          }
        }
        add_extension(name, std::move(ctx), it->first.Mark());
      }
    }
    if (!graph_.publish.empty() && !graph_.extensions.count("dds")) {
      bool declared = false;
      if (ext && ext.IsMap()) declared = static_cast<bool>(ext["dds"]);
      if (!declared) add_extension("dds", ExtensionContext{}, first_publish_mark_);
    }
  }

  const YAML::Node& root_;
  Registry& registry_;
  const LoadOptions& options_;
  Diagnostics& diags_;
  GraphDef graph_;
  std::vector<NodeEntry> nodes_;
  std::map<std::string, std::vector<OverrideEntry>> overrides_;
  std::map<std::string, std::set<std::string>> connected_;
  struct PendingCheck {
    const NodeEntry* entry;
    std::map<std::string, std::pair<SourceLoc, std::string>> param_loc;  // place, " (from --set)"
  };
  std::vector<PendingCheck> pending_checks_;
  std::size_t default_queue_ = kDefaultQueue;
  QueuePolicy default_policy_ = QueuePolicy::kBlock;
  YAML::Mark first_publish_mark_ = YAML::Mark::null_mark();
};

// Semantic diagnostics are more specific than structural ones about the same place.
std::vector<Diagnostic> merge(std::vector<Diagnostic> structural, std::vector<Diagnostic> semantic,
                              const std::string& file, const std::vector<std::string>& overrides) {
  std::set<std::tuple<std::string, int, int>> places;
  for (const auto& d : semantic) places.insert({d.loc.file, d.loc.line, d.loc.col});
  std::vector<Diagnostic> all;
  for (auto& d : structural) {
    if (d.loc.line > 0 && places.count({d.loc.file, d.loc.line, d.loc.col})) continue;
    all.push_back(std::move(d));
  }
  for (auto& d : semantic) all.push_back(std::move(d));
  // The file first, in file order; then the --set overrides in command-line order.
  auto rank = [&](const Diagnostic& d) -> std::size_t {
    if (d.loc.file == file) return 0;
    for (std::size_t i = 0; i < overrides.size(); ++i) {
      if (d.loc.file == "--set " + overrides[i]) return i + 1;
    }
    return overrides.size() + 1;
  };
  std::stable_sort(all.begin(), all.end(), [&](const Diagnostic& a, const Diagnostic& b) {
    if (rank(a) != rank(b)) return rank(a) < rank(b);
    if (a.loc.line != b.loc.line) return a.loc.line < b.loc.line;
    return a.loc.col < b.loc.col;
  });
  return all;
}

// Walks the document as everything after it will (aliases expanded) and stops at the
// first node past kMaxYamlNodes or kMaxYamlDepth, before anything is built from it.
void check_yaml_limits(const YAML::Node& root, const std::string& name) {
  struct Item {
    YAML::Node node;
    std::size_t depth;
  };
  std::vector<Item> stack{{root, 1}};
  std::size_t count = 0;
  while (!stack.empty()) {
    Item item = std::move(stack.back());
    stack.pop_back();
    const YAML::Node& n = item.node;
    if (++count > kMaxYamlNodes || item.depth > kMaxYamlDepth) {
      Diagnostics d(name);
      const std::string msg =
          count > kMaxYamlNodes
              ? "the graph file expands to more than " + std::to_string(kMaxYamlNodes) +
                    " YAML nodes (aliases counted at every use); an alias of the node here is used too often"
              : "the graph file nests deeper than " + std::to_string(kMaxYamlDepth) +
                    " levels (aliases counted at every use)";
      throw GraphError({{d.loc(n.Mark()), msg}});
    }
    if (n.IsMap()) {
      for (auto it = n.begin(); it != n.end(); ++it) {
        stack.push_back({it->second, item.depth + 1});
        stack.push_back({it->first, item.depth + 1});
      }
    } else if (n.IsSequence()) {
      for (const auto& child : n) stack.push_back({child, item.depth + 1});
    }
  }
}

GraphDef load(const YAML::Node& root, Registry& registry, const LoadOptions& options, const std::string& name,
              const std::string& file) {
  check_yaml_limits(root, name);
  Diagnostics structural(name);
  if (!root.IsMap()) {
    SourceLoc l{name, 1, 1};
    if (!root.Mark().is_null() && root.IsDefined() && !root.IsNull()) l = structural.loc(root.Mark());
    throw GraphError(
        {{l, "expected a graph: a mapping with 'graph' and 'nodes', got " + describe_yaml(root)}});
  }
  JsonBuilder builder(structural);
  Path path;
  const json doc = builder.convert(root, path);
  check_schema(doc, builder.marks(), structural);

  Diagnostics semantic(name);
  SemanticPass pass(root, registry, options, semantic, file);
  GraphDef graph = pass.run();
  auto all = merge(std::move(structural.list()), std::move(semantic.list()), name, options.overrides);
  if (options.loader) {
    // The search path is spelled out once, in the first diagnostic that needs it.
    const std::string full = "not found on the search path: " + join(options.loader->search_path(), ":");
    bool shown = false;
    for (auto& d : all) {
      const auto at = d.message.find(full);
      if (at == std::string::npos) continue;
      if (shown) d.message.replace(at, full.size(), "not found on the search path (listed above)");
      shown = true;
    }
  }
  if (!all.empty()) throw GraphError(std::move(all));
  return graph;
}

GraphDef parse_and_load(const std::string& text, Registry& registry, const LoadOptions& options,
                        const std::string& name, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    SourceLoc l{name, e.mark.line + 1, e.mark.column + 1};
    if (e.mark.is_null()) l.line = l.col = 0;
    throw GraphError({{l, "invalid YAML: " + e.msg}});
  }
  return load(root, registry, options, name, file);
}

std::string dot_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

GraphDef load_graph_file(const std::string& path, Registry& registry, const LoadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw GraphError({{SourceLoc{path, 0, 0}, "cannot open graph file"}});
  std::ostringstream text;
  text << in.rdbuf();
  return parse_and_load(text.str(), registry, options, path, path);
}

GraphDef load_graph_string(const std::string& yaml, Registry& registry, const LoadOptions& options,
                           const std::string& name) {
  return parse_and_load(yaml, registry, options, name, "");
}

std::string to_dot(const GraphDef& graph, const Registry& registry) {
  std::ostringstream s;
  s << "digraph \"" << dot_escape(graph.name.empty() ? "graph" : graph.name) << "\" {\n";
  s << "  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n  edge [fontname=\"Helvetica\", "
       "fontsize=10];\n";
  for (const auto& n : graph.nodes) {
    std::string label = dot_escape(n.name) + "\\n(" + dot_escape(n.type) + ")";
    if (n.parallel > 1) label += "\\nx" + std::to_string(n.parallel);
    std::string shape;
    if (const NodeType* t = registry.find(n.type)) {
      if (t->spec.is_source()) shape = ", shape=invhouse";
      if (t->spec.is_sink()) shape = ", shape=house";
    }
    s << "  \"" << dot_escape(n.name) << "\" [label=\"" << label << "\"" << shape << "];\n";
  }
  const EdgeDef defaults;
  for (const auto& e : graph.edges) {
    std::string label = dot_escape(e.from_port + " -> " + e.to_port);
    std::vector<std::string> extra;
    if (e.policy != defaults.policy) extra.push_back(queue_policy_name(e.policy));
    if (e.queue != defaults.queue) extra.push_back("queue " + std::to_string(e.queue));
    if (!extra.empty()) label += "\\n" + dot_escape(join(extra));
    s << "  \"" << dot_escape(e.from_node) << "\" -> \"" << dot_escape(e.to_node) << "\" [label=\"" << label
      << "\"];\n";
  }
  for (std::size_t i = 0; i < graph.publish.size(); ++i) {
    const auto& p = graph.publish[i];
    s << "  \"topic_" << i << "\" [label=\"" << dot_escape(p.topic) << "\", shape=note, style=dashed];\n";
    s << "  \"" << dot_escape(p.node) << "\" -> \"topic_" << i << "\" [label=\"" << dot_escape(p.port)
      << "\", style=dashed];\n";
  }
  s << "}\n";
  return s.str();
}

}  // namespace rgbdflow
