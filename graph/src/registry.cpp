// Node type registry and the dlopen plugin loader.
#include "rgbdflow/graph/registry.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>

namespace rgbdflow {

namespace fs = std::filesystem;

namespace {
constexpr const char* kNodePrefix = "rgbdflow_node_";
constexpr const char* kExtPrefix = "rgbdflow_ext_";

using AbiFn = int (*)();
using RegisterFn = void (*)(Registry*);

std::vector<std::string> split_path(const char* value) {
  std::vector<std::string> out;
  if (value == nullptr) return out;
  std::string s(value);
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t end = s.find(':', start);
    std::string part = s.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!part.empty()) out.push_back(part);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

/// Directory of the shared object this code lives in (librgbdflow_graph.so).
std::string own_library_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&split_path), &info) != 0 && info.dli_fname != nullptr) {
    return fs::path(info.dli_fname)
        .parent_path()
        .lexically_normal()
        .string();  // prefix/bin/../lib -> prefix/lib
  }
  return {};
}
}  // namespace

void Registry::add(NodeType type) {
  if (types_.count(type.name) != 0) {
    throw PluginError("node type '" + type.name + "' is registered twice (" +
                      types_.at(type.name).plugin_path + " and " + current_plugin_ + ")");
  }
  type.plugin_path = current_plugin_;
  std::string name = type.name;
  types_.emplace(std::move(name), std::move(type));
}

void Registry::add_extension(const std::string& name, ExtensionFactory factory) {
  extensions_[name] = std::move(factory);
}

const NodeType* Registry::find(std::string_view name) const {
  auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

const ExtensionFactory* Registry::find_extension(std::string_view name) const {
  auto it = extensions_.find(name);
  return it == extensions_.end() ? nullptr : &it->second;
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> out;
  for (const auto& [name, _] : types_) out.push_back(name);
  return out;
}

std::vector<std::string> Registry::extension_names() const {
  std::vector<std::string> out;
  for (const auto& [name, _] : extensions_) out.push_back(name);
  return out;
}

PluginLoader::PluginLoader() : PluginLoader(default_search_path()) {}
PluginLoader::PluginLoader(std::vector<std::string> search_path) : search_path_(std::move(search_path)) {}

std::vector<std::string> PluginLoader::default_search_path() {
  std::vector<std::string> path = split_path(std::getenv("RGBDFLOW_PLUGIN_PATH"));
  // Next to the runtime library: lib/rgbdflow of the tree this library is in (the
  // build tree, or the prefix it was installed to, wherever that is). Nothing else:
  // an installed binary never picks up plugins of the tree it was built in.
  const std::string lib_dir = own_library_dir();
  if (!lib_dir.empty()) {
    path.push_back((fs::path(lib_dir) / "rgbdflow").string());
  } else {
#ifdef RGBDFLOW_INSTALL_PLUGIN_DIR
    path.emplace_back(RGBDFLOW_INSTALL_PLUGIN_DIR);  // only if dladdr cannot tell
#endif
  }
  std::vector<std::string> unique;
  std::set<std::string> seen;
  for (auto& p : path) {
    std::error_code ec;
    const std::string key = fs::weakly_canonical(p, ec).string();
    if (seen.insert(ec ? p : key).second) unique.push_back(p);
  }
  return unique;
}

std::string PluginLoader::find_file(const std::string& file_name) const {
  for (const auto& dir : search_path_) {
    const fs::path candidate = fs::path(dir) / file_name;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return candidate.string();
  }
  return {};
}

void PluginLoader::load_file(const std::string& path, Registry& registry) {
  const std::string canonical = fs::weakly_canonical(path).string();
  if (std::find(loaded_.begin(), loaded_.end(), canonical) != loaded_.end()) return;
  // RTLD_LOCAL: plugins do not see each other's symbols; the runtime library is
  // shared by all of them through the normal dependency.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* err = dlerror();
    throw PluginError("cannot load plugin " + path + ": " + (err ? err : "unknown dlopen error"));
  }
  auto abi = reinterpret_cast<AbiFn>(dlsym(handle, "rgbdflow_plugin_abi_version"));
  auto reg = reinterpret_cast<RegisterFn>(dlsym(handle, "rgbdflow_plugin_register"));
  if (abi == nullptr || reg == nullptr) {
    dlclose(handle);
    throw PluginError("plugin " + path +
                      " has no rgbdflow entry point (rgbdflow_plugin_abi_version / "
                      "rgbdflow_plugin_register): was it built with RGBDFLOW_NODE?");
  }
  const int version = abi();
  if (version != kAbiVersion) {
    dlclose(handle);
    throw PluginError("plugin " + path + " was built for rgbdflow ABI version " + std::to_string(version) +
                      ", this runtime has ABI version " + std::to_string(kAbiVersion) +
                      ": rebuild the plugin");
  }
  registry.set_current_plugin(path);
  try {
    reg(&registry);
  } catch (...) {
    registry.set_current_plugin({});
    throw;
  }
  registry.set_current_plugin({});
  loaded_.push_back(canonical);
  // Handles stay open for the life of the process: node code must outlive every
  // object it created, and unloading buys nothing here.
}

bool PluginLoader::load_node_type(std::string_view type, Registry& registry) {
  if (registry.find(type) != nullptr) return true;
  const std::string path = find_file(std::string(kNodePrefix) + std::string(type) + ".so");
  if (path.empty()) return false;
  load_file(path, registry);
  return registry.find(type) != nullptr;
}

bool PluginLoader::load_extension(std::string_view name, Registry& registry) {
  if (registry.find_extension(name) != nullptr) return true;
  const std::string path = find_file(std::string(kExtPrefix) + std::string(name) + ".so");
  if (path.empty()) return false;
  load_file(path, registry);
  return registry.find_extension(name) != nullptr;
}

std::vector<std::string> PluginLoader::load_all(Registry& registry) {
  std::vector<std::string> errors;
  for (const auto& dir : search_path_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (entry.path().extension() == ".so" &&
          (name.rfind(kNodePrefix, 0) == 0 || name.rfind(kExtPrefix, 0) == 0))
        files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      const std::string stem = f.stem().string();
      if (stem.rfind(kNodePrefix, 0) == 0 && registry.find(stem.substr(std::string(kNodePrefix).size())))
        continue;
      try {
        load_file(f.string(), registry);
      } catch (const std::exception& e) {
        errors.emplace_back(e.what());
      }
    }
  }
  return errors;
}

std::vector<std::string> PluginLoader::available_node_types() const {
  std::set<std::string> names;
  for (const auto& dir : search_path_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string stem = entry.path().stem().string();
      if (entry.path().extension() == ".so" && stem.rfind(kNodePrefix, 0) == 0)
        names.insert(stem.substr(std::string(kNodePrefix).size()));
    }
  }
  return {names.begin(), names.end()};
}

std::string closest_match(std::string_view word, const std::vector<std::string>& candidates) {
  auto distance = [](std::string_view a, std::string_view b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
      }
      std::swap(prev, cur);
    }
    return prev[b.size()];
  };
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

}  // namespace rgbdflow
