// The validated description of a graph, as the YAML loader produces it and the
// executor runs it. Plain data; every element remembers where it came from.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "rgbdflow/graph/align.hpp"
#include "rgbdflow/graph/error.hpp"
#include "rgbdflow/graph/extension.hpp"
#include "rgbdflow/graph/params.hpp"

namespace rgbdflow {

enum class QueuePolicy {
  kBlock,       ///< lossless: the producer is not scheduled while the queue is full
  kDropOldest,  ///< a full queue evicts its oldest message (counted)
  kLatest,      ///< keeps only the newest message (capacity 1; counted)
};
const char* queue_policy_name(QueuePolicy p);

struct EdgeDef {
  std::string from_node;
  std::string from_port;
  std::string to_node;
  std::string to_port;
  std::size_t queue = 4;  ///< capacity [messages]
  QueuePolicy policy = QueuePolicy::kBlock;
  SourceLoc loc;
};

struct NodeDef {
  std::string name;
  std::string type;
  Params params;     ///< validated, defaults filled in
  int parallel = 1;  ///< instances of a stateless node
  AlignBy align = AlignBy::kSeq;
  double align_tolerance_s = 0.0;  ///< kStamp: max |Δt| of partners [s]
  SourceLoc loc;
};

struct GraphDef {
  std::string name;
  std::string file;            ///< the YAML file, "" for inline text
  std::vector<NodeDef> nodes;  ///< in file order
  std::vector<EdgeDef> edges;
  /// Extension name -> its section and the node keys it owns; an extension whose keys a
  /// node uses is here even when the graph has no section for it.
  std::map<std::string, ExtensionContext> extensions;

  [[nodiscard]] const NodeDef* find_node(const std::string& name) const;
};

}  // namespace rgbdflow
