// The graph schema and the structural check (see schema.hpp).
#include "schema.hpp"

// GCC 12 reports a false -Wrestrict inside std::string::replace inlined from
// valijson's json_pointer; the location is libstdc++'s, so it is silenced for the TU.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <regex>
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

namespace rgbdflow::detail {

namespace {

/// $RGBDFLOW_SCHEMA, else the source tree's schema, else the installed one.
std::string schema_path() {
  if (const char* env = std::getenv("RGBDFLOW_SCHEMA"); env && *env) return env;
  std::string looked;
  for (const char* file : {RGBDFLOW_SCHEMA_FILE, RGBDFLOW_INSTALL_SCHEMA_FILE}) {
    if (std::ifstream(file).good()) return file;
    looked += std::string(" ") + file;
  }
  throw GraphError({{SourceLoc{"graph.schema.json", 0, 0},
                     "graph schema not found (set RGBDFLOW_SCHEMA; looked in:" + looked + ")"}});
}

struct LoadedSchema {
  json document;
  valijson::Schema schema;
};

/// The schema with `node_keys` added to a node's properties, read and parsed once per set of keys.
const LoadedSchema& load_schema(const std::vector<NodeKey>& node_keys) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<LoadedSchema>> cache;
  const std::string path = schema_path();
  std::string id = path;
  for (const auto& k : node_keys) id += '\n' + k.name + '\n' + k.schema;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(id); it != cache.end()) return *it->second;
  auto loaded = std::make_unique<LoadedSchema>();
  const SourceLoc where{path, 0, 0};
  std::ifstream in(path);
  if (!in) throw GraphError({{where, "cannot read the graph schema"}});
  try {
    loaded->document = json::parse(in);
  } catch (const std::exception& e) {
    throw GraphError({{where, std::string("invalid graph schema: ") + e.what()}});
  }
  for (const auto& k : node_keys) {
    try {
      loaded->document["definitions"]["node"]["properties"][k.name] = json::parse(k.schema);
    } catch (const std::exception& e) {
      throw GraphError({{where, "invalid schema of node key '" + k.name + "': " + e.what()}});
    }
  }
  try {
    valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
    valijson::adapters::NlohmannJsonAdapter adapter(loaded->document);
    parser.populateSchema(adapter, loaded->schema);
  } catch (const std::exception& e) {
    throw GraphError({{where, std::string("invalid graph schema: ") + e.what()}});
  }
  return *cache.emplace(id, std::move(loaded)).first->second;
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

// Calls `visit` on the schema node `node` and on every branch of its oneOf/anyOf,
// following $ref.
template <class Visit>
void for_each_branch(const json& root, const json* node, Visit&& visit) {
  const json* r = resolve_ref(root, node);
  if (!r || !r->is_object()) return;
  visit(*r);
  for (const char* combo : {"oneOf", "anyOf"})
    if (auto c = r->find(combo); c != r->end() && c->is_array())
      for (const auto& branch : *c) for_each_branch(root, &branch, visit);
}

std::set<std::string> schema_property_names(const json& root, const json* node) {
  std::set<std::string> names;
  for_each_branch(root, node, [&](const json& s) {
    if (auto p = s.find("properties"); p != s.end())
      for (auto it = p->begin(); it != p->end(); ++it) names.insert(it.key());
  });
  return names;
}

// The strings an `enum` allows at `node`.
std::vector<std::string> schema_choices(const json& root, const json* node) {
  std::vector<std::string> out;
  for_each_branch(root, node, [&](const json& s) {
    if (auto e = s.find("enum"); e != s.end())
      for (const auto& c : *e)
        if (c.is_string()) out.push_back(c.get<std::string>());
  });
  return out;
}

std::string dotted(const Path& path) { return path.empty() ? "the graph file" : "'" + join(path, ".") + "'"; }

std::string quoted_tail(const std::string& description) {
  // valijson puts the offending property name last, in single quotes.
  const auto end = description.rfind('\'');
  if (end == std::string::npos || end == 0) return {};
  const auto begin = description.rfind('\'', end - 1);
  if (begin == std::string::npos) return {};
  return description.substr(begin + 1, end - begin - 1);
}

}  // namespace

std::set<std::string> schema_node_keys() {
  const json& doc = load_schema({}).document;
  return schema_property_names(doc, &doc.at("definitions").at("node"));
}

void check_schema(const Document& doc, const std::vector<NodeKey>& node_keys, Diagnostics& diags) {
  const LoadedSchema& loaded = load_schema(node_keys);
  valijson::Validator validator;
  valijson::ValidationResults results;
  valijson::adapters::NlohmannJsonAdapter target(doc.value);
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

  std::set<std::pair<Path, std::string>> reported;
  std::set<Path> generic_done;
  for (const auto& err : errors) {
    const json* here = schema_at(loaded.document, &loaded.document, err.path, 0);
    if (is_required(err)) {
      const std::string key = quoted_tail(err.description);
      if (!reported.insert({err.path, "required:" + key}).second) continue;
      std::string msg = err.path.empty() ? "missing required key '" + key + "'"
                                         : dotted(err.path) + " is missing required key '" + key + "'";
      Path key_path = err.path;
      key_path.push_back(key);
      if (const json* ks = schema_at(loaded.document, &loaded.document, key_path, 0))
        msg += " (" + schema_expectation(loaded.document, ks) + ")";
      if (err.path.empty()) {
        diags.error(SourceLoc{diags.file(), 1, 1}, msg);
      } else {
        diags.error(doc.mark(err.path), msg);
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
      diags.error(doc.mark(p), msg);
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
    const json* v = doc.at(err.path);
    std::string msg = dotted(err.path) + ": expected " + schema_expectation(loaded.document, here);
    if (v) msg += ", got " + doc.describe(err.path);
    if (v && v->is_string())
      msg += did_you_mean(v->get<std::string>(), schema_choices(loaded.document, here));
    diags.error(doc.mark(err.path, false), msg);
  }
}

}  // namespace rgbdflow::detail
