// GraphDef helpers and the names of its enums.
#include "rgbdflow/graph/graph_def.hpp"

namespace rgbdflow {

// Indexed by the enumerators, in declaration order.
const char* queue_policy_name(QueuePolicy p) {
  static constexpr const char* kNames[] = {"block", "drop_oldest", "latest"};
  return kNames[static_cast<int>(p)];
}

const NodeDef* GraphDef::find_node(const std::string& name) const {
  for (const auto& n : nodes)
    if (n.name == name) return &n;
  return nullptr;
}

}  // namespace rgbdflow
