// The YAML graph loader: YAML text -> JSON with places (within the alias limits) ->
// schema check (the graph schema plus the node keys extensions own) -> semantic checks
// against the registry -> GraphDef. Every problem is collected as a Diagnostic with file:line:col;
// nothing is constructed here.
#include "rgbdflow/graph/loader.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <tuple>

#include "schema.hpp"
#include "semantic.hpp"

namespace rgbdflow {

namespace {

using namespace detail;

// Semantic diagnostics are more specific than structural ones about the same place.
std::vector<Diagnostic> merge(std::vector<Diagnostic> structural, std::vector<Diagnostic> semantic,
                              const std::string& file, const std::vector<std::string>& overrides) {
  std::set<std::tuple<std::string, int, int>> places;
  for (const auto& d : semantic) places.insert({d.loc.file, d.loc.line, d.loc.col});
  std::vector<Diagnostic> all;
  for (auto& d : structural)
    if (d.loc.line <= 0 || !places.count({d.loc.file, d.loc.line, d.loc.col})) all.push_back(std::move(d));
  for (auto& d : semantic) all.push_back(std::move(d));
  // The file first, in file order; then the --set overrides in command-line order.
  auto rank = [&](const Diagnostic& d) -> std::size_t {
    if (d.loc.file == file) return 0;
    for (std::size_t i = 0; i < overrides.size(); ++i)
      if (d.loc.file == "--set " + overrides[i]) return i + 1;
    return overrides.size() + 1;
  };
  std::stable_sort(all.begin(), all.end(), [&](const Diagnostic& a, const Diagnostic& b) {
    return std::make_tuple(rank(a), a.loc.line, a.loc.col) < std::make_tuple(rank(b), b.loc.line, b.loc.col);
  });
  return all;
}

// The node keys extensions own. A node key the graph schema does not define and no
// loaded extension owns makes the loader load every extension plugin on the search
// path to find its owner (a plugin that fails to load is reported at the key).
std::vector<NodeKey> owned_node_keys(const Document& doc, Registry& registry, const LoadOptions& options,
                                     const std::set<std::string>& schema_keys, Diagnostics& diags) {
  std::optional<std::pair<std::string, YAML::Mark>> unowned;  // the first node key nobody owns yet
  for (const auto& n : doc.keys({"nodes"}))
    for (const auto& k : doc.keys({"nodes", n}))
      if (options.loader && !unowned && !schema_keys.count(k) && !registry.extension_owning(k))
        unowned.emplace(k, doc.mark({"nodes", n, k}));
  if (unowned) {
    const std::vector<std::string> errors = options.loader->load_all(registry, true);
    if (!registry.extension_owning(unowned->first))
      for (const auto& e : errors)
        diags.error(unowned->second, "cannot look for the owner of this key: " + e);
  }
  std::vector<NodeKey> keys;
  for (const auto& name : registry.extension_names())
    for (const auto& k : registry.find_extension(name)->node_keys) keys.push_back(k);
  return keys;
}

GraphDef load(const YAML::Node& root, Registry& registry, const LoadOptions& options, const std::string& name,
              const std::string& file) {
  Diagnostics structural(name);
  const Document doc = to_json(root, structural);
  if (!doc.value.is_object()) {
    SourceLoc l{name, 1, 1};
    if (!root.Mark().is_null() && root.IsDefined() && !root.IsNull()) l = structural.loc(root.Mark());
    throw GraphError({{l, "expected a graph: a mapping with 'graph' and 'nodes', got " + doc.describe({})}});
  }
  const std::set<std::string> schema_keys = schema_node_keys();
  check_schema(doc, owned_node_keys(doc, registry, options, schema_keys, structural), structural);

  Diagnostics semantic(name);
  GraphDef graph = check_semantics(doc, registry, options, schema_keys, semantic, file);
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

}  // namespace rgbdflow
