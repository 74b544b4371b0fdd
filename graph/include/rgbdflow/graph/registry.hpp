// Node type registry, plugin loader (dlopen) and the registration macros.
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

/// Finds node plugins (`rgbdflow_node_<type>.so`) and extension plugins
/// (`rgbdflow_ext_<name>.so`) on a search path and loads them with dlopen.
/// Search order: $RGBDFLOW_PLUGIN_PATH (colon-separated), then `rgbdflow/` next to
/// the runtime library (build/lib/rgbdflow in the build tree, <prefix>/lib/rgbdflow
/// when installed; an installed binary does not search the build tree).
class PluginLoader {
 public:
  PluginLoader();
  explicit PluginLoader(std::vector<std::string> search_path);

  [[nodiscard]] static std::vector<std::string> default_search_path();
  [[nodiscard]] const std::vector<std::string>& search_path() const { return search_path_; }

  /// Loads one shared object. Throws PluginError naming the file and the reason: not
  /// a complete ELF shared object for this machine (checked by reading the file before
  /// dlopen maps it: a truncated file is refused, never a SIGBUS), no rgbdflow entry
  /// point, not loadable, or built against another ABI version.
  void load_file(const std::string& path, Registry& registry);
  /// Loads the plugin that provides node `type` if not yet in `registry`.
  /// Returns false when no plugin file of that name is on the search path; throws
  /// PluginError when the plugin fails to load or does not register `type`.
  bool load_node_type(std::string_view type, Registry& registry);
  bool load_extension(std::string_view name, Registry& registry);
  /// Loads every plugin on the search path (for `rgbdflow nodes`), or only the
  /// extension plugins (to learn which node keys they own). Errors of single plugins
  /// are collected, not thrown.
  std::vector<std::string> load_all(Registry& registry, bool extensions_only = false);
  /// Node type names available on the search path, from file names (no dlopen).
  [[nodiscard]] std::vector<std::string> available_node_types() const;

  /// A search path entry that exists but is not a readable directory is skipped with a
  /// warning, once per entry, through this handler (default: "warning: ..." on stderr).
  void set_warning_handler(std::function<void(const std::string&)> handler) { warn_ = std::move(handler); }

 private:
  [[nodiscard]] std::string find_file(const std::string& file_name) const;
  /// False (after warning once) when `dir` exists but cannot be searched.
  bool usable_dir(const std::string& dir) const;
  std::vector<std::string> search_path_;
  std::vector<std::string> loaded_;
  std::function<void(const std::string&)> warn_;
  mutable std::map<std::string, bool> dir_ok_;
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
