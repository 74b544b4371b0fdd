// GraphDef helpers and enum names.
#include "rgbdflow/graph/graph_def.hpp"

namespace rgbdflow {

const char* queue_policy_name(QueuePolicy p) {
  switch (p) {
    case QueuePolicy::kBlock:
      return "block";
    case QueuePolicy::kDropOldest:
      return "drop_oldest";
    case QueuePolicy::kLatest:
      return "latest";
  }
  return "?";
}

const char* align_by_name(AlignBy a) {
  switch (a) {
    case AlignBy::kSeq:
      return "seq";
    case AlignBy::kStamp:
      return "stamp";
    case AlignBy::kAny:
      return "any";
  }
  return "?";
}

const NodeDef* GraphDef::find_node(const std::string& name) const {
  for (const auto& n : nodes)
    if (n.name == name) return &n;
  return nullptr;
}

}  // namespace rgbdflow
