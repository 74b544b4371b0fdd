// The node type registry and closest_match.
#include "rgbdflow/graph/registry.hpp"

#include <algorithm>
#include <stdexcept>

namespace rgbdflow {

void Registry::add(NodeType type) {
  if (types_.count(type.name) != 0) {
    throw PluginError("node type '" + type.name + "' is registered twice (" +
                      types_.at(type.name).plugin_path + " and " + current_plugin_ + ")");
  }
  type.plugin_path = current_plugin_;
  // The static parameter checks run before every construction, however the node is built.
  if (type.create) {
    type.create = [inner = std::move(type.create), spec = type.spec](const NodeConfig& config) {
      NodeConfig c = config;
      c.params.attach(spec.bindings());  // what Params::bind<Options>() uses
      const ParamErrors errors = spec.check_params(c);
      if (!errors.empty()) {
        std::string msg;
        for (const auto& e : errors.list()) {
          if (!msg.empty()) msg += "; ";
          msg += (e.param.empty() ? "" : "parameter '" + e.param + "': ") + e.message;
        }
        throw std::invalid_argument(msg);
      }
      return inner(c);
    };
  }
  std::string name = type.name;
  types_.emplace(std::move(name), std::move(type));
}

void Registry::add_extension(const std::string& name, ExtensionFactory factory,
                             std::vector<NodeKey> node_keys) {
  extensions_[name] = {name, std::move(factory), std::move(node_keys), current_plugin_};
}

const NodeType* Registry::find(std::string_view name) const {
  auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

const ExtensionType* Registry::find_extension(std::string_view name) const {
  auto it = extensions_.find(name);
  return it == extensions_.end() ? nullptr : &it->second;
}

const ExtensionType* Registry::extension_owning(std::string_view key) const {
  for (const auto& [name, ext] : extensions_)
    for (const auto& k : ext.node_keys)
      if (k.name == key) return &ext;
  return nullptr;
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
