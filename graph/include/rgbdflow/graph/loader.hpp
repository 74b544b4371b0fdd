// YAML graph loader: parses a graph file, validates it against
// schemas/graph.schema.json (with the node keys extensions own), then semantically
// against the node registry. Every problem becomes a Diagnostic with file:line:col;
// nothing is constructed.
#pragma once

#include <string>
#include <vector>

#include "rgbdflow/graph/graph_def.hpp"
#include "rgbdflow/graph/plugin_loader.hpp"

namespace rgbdflow {

struct LoadOptions {
  /// `--set node.param=value` overrides, applied before validation.
  std::vector<std::string> overrides;
  /// Loads plugins for node types not yet in the registry (off in pure unit tests).
  PluginLoader* loader = nullptr;
};

/// Loads and validates a graph file. Throws GraphError with every diagnostic.
GraphDef load_graph_file(const std::string& path, Registry& registry, const LoadOptions& options = {});
/// Same for YAML text; `name` stands for the file in diagnostics.
GraphDef load_graph_string(const std::string& yaml, Registry& registry, const LoadOptions& options = {},
                           const std::string& name = "<inline>");

}  // namespace rgbdflow
