// The graph schema (schemas/graph.schema.json) extended by the node keys extensions
// own, and the structural check of a graph document against it (internal header).
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "yaml_front.hpp"

namespace rgbdflow::detail {

/// The keys of a node's mapping the graph schema itself defines (type, params, ...).
std::set<std::string> schema_node_keys();

/// Checks `doc` against the graph schema with `node_keys` added to a node's keys.
/// Reports the deepest problems, each at the offending value (or key), with what the
/// schema expected there. Throws GraphError when the schema cannot be loaded.
void check_schema(const Document& doc, const std::vector<NodeKey>& node_keys, Diagnostics& diags);

}  // namespace rgbdflow::detail
