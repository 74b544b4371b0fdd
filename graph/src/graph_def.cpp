// GraphDef helpers and the names of the runtime's enums.
#include "rgbdflow/graph/graph_def.hpp"
#include "rgbdflow/graph/metrics.hpp"

namespace rgbdflow {

// Indexed by the enumerators, in declaration order.
const char* queue_policy_name(QueuePolicy p) {
  static constexpr const char* kNames[] = {"block", "drop_oldest", "latest"};
  return kNames[static_cast<int>(p)];
}

const char* align_by_name(AlignBy a) {
  static constexpr const char* kNames[] = {"seq", "stamp", "any"};
  return kNames[static_cast<int>(a)];
}

const char* node_state_name(NodeState s) {
  static constexpr const char* kNames[] = {"idle", "running", "finished", "failed"};
  return kNames[static_cast<int>(s)];
}

const NodeDef* GraphDef::find_node(const std::string& name) const {
  for (const auto& n : nodes)
    if (n.name == name) return &n;
  return nullptr;
}

}  // namespace rgbdflow
