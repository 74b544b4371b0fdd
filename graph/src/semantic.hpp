// The semantic checks of a graph file against the registry (internal header): node
// types, parameters, edges and their payload types, required inputs, cycles, extension
// sections and the node keys extensions own. Reads the Document the schema checked,
// even when the schema found problems, so that every problem is reported at once;
// values the schema refuses are skipped here (the schema reports them).
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "rgbdflow/graph/graph_def.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "yaml_front.hpp"

namespace rgbdflow::detail {

/// A `--set node.param=value` override.
struct Override {
  std::string param;
  Document value;
  SourceLoc loc;
};

/// Where each given parameter is written: place, and " (from --set)" for an override.
using ParamPlaces = std::map<std::string, std::pair<SourceLoc, std::string>>;

/// The parameter values of node `name` (the mapping at `params`, then overrides, then
/// defaults), each checked against `spec` (an override of a parameter it lacks is
/// reported too); problems go to `diags` (a missing one at `key`), places to `places`.
Params bind_params(const NodeSpec& spec, const std::string& name, const std::string& type,
                   const YAML::Mark& key, const Document& doc, const Path& params,
                   std::vector<Override>* overrides, Diagnostics& diags, ParamPlaces& places);

/// Builds the GraphDef of `doc`; every problem goes to `diags`.
GraphDef check_semantics(const Document& doc, Registry& registry, const LoadOptions& options,
                         const std::set<std::string>& node_keys, Diagnostics& diags, const std::string& file);

}  // namespace rgbdflow::detail
