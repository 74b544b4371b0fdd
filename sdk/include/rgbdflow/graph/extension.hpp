// Runtime extensions: plugins that are not pipeline steps (e.g. a transport). They
// see the graph, may tap any output port, and receive metrics once a second. An
// extension may own keys of a node's YAML mapping (`NodeKey`): it declares their
// schema, the loader checks them with the graph schema and hands them over with their
// places; a graph that uses such a key loads the extension that claims it.
// A tap must never block: it is called on a worker thread right after emission.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "rgbdflow/graph/error.hpp"
#include "rgbdflow/graph/message.hpp"
#include "rgbdflow/graph/metrics.hpp"

namespace rgbdflow {

class NodeSpec;

/// A value as written in the graph file: scalars keep their text; every part knows
/// where it is written.
struct ConfigEntry;

struct ConfigValue {
  enum class Kind { kNull, kScalar, kMap, kList };
  Kind kind = Kind::kNull;
  std::string text;                ///< kScalar
  std::vector<ConfigEntry> items;  ///< kMap, in file order
  std::vector<ConfigValue> list;   ///< kList
  SourceLoc loc;                   ///< of the value
  SourceLoc key_loc;               ///< of the key naming it (a mapping entry), else the value's

  [[nodiscard]] const ConfigValue* find(std::string_view key) const;
};

/// One entry of a mapping: its key (first) and value (second). A struct, not a
/// std::pair, so that ConfigValue may hold a vector of them while still incomplete.
struct ConfigEntry {
  std::string first;
  ConfigValue second;
};

inline const ConfigValue* ConfigValue::find(std::string_view key) const {
  for (const auto& [k, v] : items)
    if (k == key) return &v;
  return nullptr;
}

/// A key of a node's mapping an extension owns, e.g. `publish:`.
struct NodeKey {
  std::string name;
  std::string schema;  ///< JSON schema (draft 7) of the value, checked with the graph schema
};

/// One owned key as written under one node.
struct NodeSection {
  std::string node;                ///< the node's name
  std::string type;                ///< its node type
  const NodeSpec* spec = nullptr;  ///< its ports
  std::string key;
  ConfigValue value;  ///< value.key_loc: the key
};

struct ExtensionContext {
  std::string graph_name;
  std::string graph_file;
  std::map<std::string, std::string> options;    ///< the extension's own YAML section
  SourceLoc loc;                                 ///< the section, or the first owned key using it
  std::map<std::string, SourceLoc> option_locs;  ///< where each option's value is written
  std::vector<NodeSection> sections;             ///< its keys, node by node in file order
};

class PortTap {
 public:
  virtual ~PortTap() = default;
  virtual void on_packet(const Packet& packet) = 0;  ///< never blocks
};

/// A tap an extension asks for on an output port.
struct PortTapRequest {
  std::string node;
  std::string port;
  std::shared_ptr<PortTap> tap;
  SourceLoc loc;
};

class Extension {
 public:
  virtual ~Extension() = default;
  /// Load time, before any node is constructed. Throws GraphError naming the place
  /// of every bad option or section.
  virtual void configure(const ExtensionContext& ctx) = 0;
  /// Validation only (`rgbdflow validate`): the same diagnostics as configure(), as a
  /// GraphError, but nothing is created (no participant, socket or file).
  virtual void check(const ExtensionContext& /*ctx*/) {}
  /// The taps to install, after configure().
  virtual std::vector<PortTapRequest> taps() { return {}; }
  virtual void on_metrics(const MetricsSnapshot& /*snapshot*/) {}
  virtual void on_stop() {}
};

using ExtensionFactory = std::function<std::unique_ptr<Extension>()>;

struct ExtensionType {
  std::string name;
  ExtensionFactory create;
  std::vector<NodeKey> node_keys;  ///< the node keys it owns
  std::string plugin_path;         ///< the shared object it came from ("" if built in)
};

}  // namespace rgbdflow

/// Registers an extension class (with its node keys: `static std::vector<NodeKey>
/// node_keys()`, when it has any); place at the end of its .cpp.
#define RGBDFLOW_EXTENSION(ExtClass, ext_name) \
  RGBDFLOW_PLUGIN(rgbdflow_registry_) { rgbdflow_registry_.add_extension<ExtClass>(ext_name); }
