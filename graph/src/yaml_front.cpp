// The YAML front end (see yaml_front.hpp).
#include "yaml_front.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <regex>

#include "rgbdflow/graph/registry.hpp"

namespace rgbdflow::detail {

SourceLoc Diagnostics::loc(const YAML::Mark& m, int col_offset) const {
  SourceLoc l;
  l.file = file_;
  if (!m.is_null() && m.line >= 0) {
    l.line = m.line + 1;
    l.col = m.column + 1 + col_offset;
  }
  return l;
}

std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  const std::string best = closest_match(word, candidates);
  return best.empty() ? std::string() : " (did you mean '" + best + "'?)";
}

std::string join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (const auto& s : items) {
    if (!out.empty()) out += sep;
    out += s;
  }
  return out;
}

namespace {

// A graph file is small; these bound what aliases can make of it (`a: &a [*b, *b]`...,
// "billion laughs"): YAML nodes counted with every alias expanded, and nesting depth.
// to_json checks them as it walks, so nothing is built past them.
constexpr std::size_t kMaxYamlNodes = 100000;
constexpr std::size_t kMaxYamlDepth = 64;

/// Mark of a value; a null value (`key:` alone) carries the next token's, so the key's is used.
YAML::Mark value_mark(const YAML::Node& key, const YAML::Node& value) {
  if (!value.IsDefined() || value.IsNull() || value.Mark().is_null()) return key.Mark();
  return value.Mark();
}

struct Scalar {
  enum Kind { kNull, kBool, kInt, kDouble, kString } kind = kNull;
  bool b = false;
  std::int64_t i = 0;
  double d = 0;
  std::string s;
};

/// YAML 1.2 core schema resolution of a plain scalar; a quoted one is a string.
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

/// Well-formed UTF-8 (no overlong forms, surrogates or code points above U+10FFFF), as
/// nlohmann::json's serializer checks it. The schema validator measures string lengths
/// in code points and reads past the end of a malformed sequence, so malformed text
/// never reaches it.
bool valid_utf8(const std::string& text) {
  try {
    (void)json(text).dump();
    return true;
  } catch (const json::type_error&) {
    return false;
  }
}
}  // namespace

const json* Document::at(const Path& path) const {
  const json* v = &value;
  for (const auto& k : path) {
    if (v->is_object()) {
      const auto it = v->find(k);
      if (it == v->end()) return nullptr;
      v = &*it;
    } else if (v->is_array() && !k.empty() && k.find_first_not_of("0123456789") == std::string::npos) {
      const std::size_t i = std::strtoul(k.c_str(), nullptr, 10);
      if (i >= v->size()) return nullptr;
      v = &(*v)[i];
    } else {
      return nullptr;
    }
  }
  return v;
}

YAML::Mark Document::mark(const Path& path, bool key) const {
  const auto it = marks.find(path);
  if (it == marks.end()) return YAML::Mark::null_mark();
  return key && it->second.has_key ? it->second.key : it->second.value;
}

const std::vector<std::string>& Document::keys(const Path& path) const {
  static const std::vector<std::string> kNone;  // only a mapping has keys
  const auto it = marks.find(path);
  return it == marks.end() ? kNone : it->second.keys;
}

std::string Document::describe(const Path& path) const {
  const json* v = at(path);
  if (!v) return "nothing";
  const auto m = marks.find(path);
  const std::string written = m == marks.end() || m->second.text.empty() ? v->dump() : m->second.text;
  switch (v->type()) {
    case json::value_t::object:
      return v->empty() ? "an empty mapping" : "a mapping";
    case json::value_t::array:
      return "a list";
    case json::value_t::string:
      return "a string '" + v->get<std::string>() + "'";
    case json::value_t::boolean:
      return "a bool " + written;
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "an int " + written;
    case json::value_t::number_float:
      return "a double " + written;
    default:
      return "nothing";
  }
}

Document to_json(const YAML::Node& root, Diagnostics& diags) {
  Document doc;
  Path path;
  std::size_t count = 0;  // YAML nodes (keys too) seen so far, aliases counted at every use
  auto limit = [&](const YAML::Node& n, std::size_t depth) {
    if (++count <= kMaxYamlNodes && depth <= kMaxYamlDepth) return;
    throw GraphError(
        {{diags.loc(n.Mark()),
          count > kMaxYamlNodes
              ? "the graph file expands to more than " + std::to_string(kMaxYamlNodes) +
                    " YAML nodes (aliases counted at every use); an alias of the node here is used "
                    "too often"
              : "the graph file nests deeper than " + std::to_string(kMaxYamlDepth) +
                    " levels (aliases counted at every use)"}});
  };
  std::function<json(const YAML::Node&)> convert = [&](const YAML::Node& n) -> json {
    limit(n, path.size() + 1);
    if (n.IsMap()) {
      json obj = json::object();
      std::vector<std::string>& order = doc.marks[path].keys;  // std::map: stays valid
      std::map<std::string, YAML::Mark> seen;
      for (auto it = n.begin(); it != n.end(); ++it) {
        limit(it->first, path.size() + 2);
        const YAML::Mark km = it->first.Mark();
        if (!it->first.IsScalar()) {
          diags.error(km, std::string("a mapping key must be a plain name, got ") +
                              (it->first.IsMap()        ? "a mapping"
                               : it->first.IsSequence() ? "a list"
                                                        : "nothing"));
          continue;
        }
        const std::string key = it->first.Scalar();
        if (!valid_utf8(key)) {
          diags.error(km, "a mapping key is not valid UTF-8 text");
          continue;
        }
        if (auto s = seen.find(key); s != seen.end()) {
          const std::string first = std::to_string(s->second.line + 1);
          diags.error(km, path == Path{"nodes"}
                              ? "duplicate node name '" + key + "' (first defined at line " + first + ")"
                              : "duplicate key '" + key + "' (first at line " + first + ")");
          continue;
        }
        seen.emplace(key, km);
        order.push_back(key);
        path.push_back(key);
        PathMarks& m = doc.marks[path];
        m.key = km;
        m.value = value_mark(it->first, it->second);
        m.has_key = true;
        obj[key] = convert(it->second);
        path.pop_back();
      }
      return obj;
    }
    if (n.IsSequence()) {
      json arr = json::array();
      for (const auto& item : n) {
        path.push_back(std::to_string(arr.size()));
        doc.marks[path].value = item.Mark();
        arr.push_back(convert(item));
        path.pop_back();
      }
      return arr;
    }
    Scalar s = classify(n);
    if (n.IsScalar()) {
      PathMarks& m = doc.marks[path];
      m.text = n.Scalar();
      m.quoted = n.Tag() == "!";
    }
    switch (s.kind) {
      case Scalar::kBool:
        return s.b;
      case Scalar::kInt:
        return s.i;
      case Scalar::kDouble:
        return s.d;
      case Scalar::kString:
        if (valid_utf8(s.s)) return std::move(s.s);
        diags.error(n.Mark(), "a string is not valid UTF-8 text");
        return nullptr;
      case Scalar::kNull:
        break;
    }
    return nullptr;
  };
  doc.value = convert(root);
  return doc;
}

ConfigValue to_config(const Document& doc, const Path& path, const Diagnostics& diags) {
  ConfigValue c;
  const PathMarks& m = doc.marks.at(path);
  c.loc = diags.loc(m.value);
  c.key_loc = m.has_key ? diags.loc(m.key) : c.loc;
  const json& v = *doc.at(path);
  Path child = path;
  child.emplace_back();
  if (v.is_object()) {
    c.kind = ConfigValue::Kind::kMap;
    for (const auto& k : m.keys) {
      child.back() = k;
      c.items.push_back({k, to_config(doc, child, diags)});
    }
  } else if (v.is_array()) {
    c.kind = ConfigValue::Kind::kList;
    for (std::size_t i = 0; i < v.size(); ++i) {
      child.back() = std::to_string(i);
      c.list.push_back(to_config(doc, child, diags));
    }
  } else if (!v.is_null()) {
    c.kind = ConfigValue::Kind::kScalar;
    c.text = m.text;
  }
  return c;
}

}  // namespace rgbdflow::detail
