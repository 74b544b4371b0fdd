// The plugin loader (dlopen): finds node and extension plugins on a search path and
// registers what they provide into a Registry.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "rgbdflow/graph/registry.hpp"

namespace rgbdflow {

/// Finds node plugins (`rgbdflow_node_<type>.so`) and extension plugins
/// (`rgbdflow_ext_<name>.so`) on a search path and loads them with dlopen.
/// Search order: $RGBDFLOW_PLUGIN_PATH (colon-separated), then `rgbdflow/` next to
/// the host library (build/lib/rgbdflow in the build tree, <prefix>/lib/rgbdflow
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
  /// The .so files of the search path's usable directories, each directory's sorted.
  [[nodiscard]] std::vector<std::string> plugin_files() const;
  /// False (after warning once) when `dir` exists but cannot be searched.
  bool usable_dir(const std::string& dir) const;
  std::vector<std::string> search_path_;
  std::vector<std::string> loaded_;
  std::function<void(const std::string&)> warn_;
  mutable std::map<std::string, bool> dir_ok_;
};

}  // namespace rgbdflow
