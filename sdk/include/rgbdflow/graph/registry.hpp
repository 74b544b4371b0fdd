// The node type registry plugins register into, and the registration macros (the
// plugin loader that fills it is the runtime's: rgbdflow/graph/plugin_loader.hpp).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rgbdflow/graph/extension.hpp"
#include "rgbdflow/graph/node.hpp"

namespace rgbdflow {

class Registry {
 public:
  /// Adds a node type; a second type of the same name is a PluginError.
  void add(NodeType type);
  template <class N>
  void add_node(const std::string& name) {
    NodeType t;
    t.name = name;
    N::describe(t.spec);
    t.create = [](const NodeConfig& c) -> std::unique_ptr<Node> { return std::make_unique<N>(c); };
    add(std::move(t));
  }
  /// Adds an extension type; `node_keys` are the keys of a node's mapping it owns.
  void add_extension(const std::string& name, ExtensionFactory factory, std::vector<NodeKey> node_keys = {});
  template <class E>
  void add_extension(const std::string& name) {
    std::vector<NodeKey> keys;
    if constexpr (requires { E::node_keys(); }) keys = E::node_keys();
    add_extension(
        name, [] { return std::make_unique<E>(); }, std::move(keys));
  }

  [[nodiscard]] const NodeType* find(std::string_view name) const;
  [[nodiscard]] const ExtensionType* find_extension(std::string_view name) const;
  /// The extension that owns node key `key`, or nullptr.
  [[nodiscard]] const ExtensionType* extension_owning(std::string_view key) const;
  [[nodiscard]] std::vector<std::string> names() const;
  [[nodiscard]] std::vector<std::string> extension_names() const;

  /// Plugin currently being registered (set by the loader, recorded in NodeType).
  void set_current_plugin(std::string path) { current_plugin_ = std::move(path); }

 private:
  std::map<std::string, NodeType, std::less<>> types_;
  std::map<std::string, ExtensionType, std::less<>> extensions_;
  std::string current_plugin_;
};

/// "did you mean 'x'?" helper: the closest candidate by edit distance, or "".
std::string closest_match(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace rgbdflow

#define RGBDFLOW_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))

/// Custom registration body for a plugin with several types:
///   RGBDFLOW_PLUGIN(registry) { registry.add_node<A>("a"); registry.add_node<B>("b"); }
#define RGBDFLOW_PLUGIN(registry_var)                                                          \
  RGBDFLOW_PLUGIN_EXPORT int rgbdflow_plugin_abi_version() { return ::rgbdflow::kAbiVersion; } \
  static void rgbdflow_plugin_register_impl(::rgbdflow::Registry& registry_var);               \
  RGBDFLOW_PLUGIN_EXPORT void rgbdflow_plugin_register(::rgbdflow::Registry* r) {              \
    rgbdflow_plugin_register_impl(*r);                                                         \
  }                                                                                            \
  static void rgbdflow_plugin_register_impl(::rgbdflow::Registry& registry_var)

/// Registers one node class under a type name; place at the end of the node's .cpp.
#define RGBDFLOW_NODE(NodeClass, type_name) \
  RGBDFLOW_PLUGIN(rgbdflow_registry_) { rgbdflow_registry_.add_node<NodeClass>(type_name); }
