// `rgbdflow nodes | inspect TYPE`: introspection of the loadable node types, in the
// spirit of gst-inspect.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "rgbdflow/graph/plugin_loader.hpp"

namespace rgbdflow::cli {
namespace {

std::string first_line(const std::string& doc) {
  const auto end = doc.find('\n');
  return end == std::string::npos ? doc : doc.substr(0, end);
}

std::string traits_text(const NodeSpec& spec) {
  std::vector<std::string> t;
  if (spec.is_source()) t.emplace_back("source (no inputs; runs until it finishes)");
  if (spec.is_sink()) t.emplace_back("sink (flushes its outputs at the end, on error and on Ctrl-C)");
  if (spec.is_stateless()) t.emplace_back("stateless (may run as `parallel: N`)");
  if (t.empty()) t.emplace_back("stateful (one instance, messages in order)");
  std::string out;
  for (const auto& s : t) out += "  " + s + "\n";
  return out;
}

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void print_ports(std::ostream& os, const char* title, const std::vector<PortSpec>& ports) {
  os << title << ":\n";
  if (ports.empty()) {
    os << "  none\n";
    return;
  }
  std::size_t w = 0, tw = 0;
  for (const auto& p : ports) {
    w = std::max(w, p.name.size());
    tw = std::max(tw, p.type.size());
  }
  for (const auto& p : ports) {
    os << "  " << std::left << std::setw(static_cast<int>(w)) << p.name << "  "
       << std::setw(static_cast<int>(tw)) << p.type << "  " << p.doc << (p.optional ? " [optional]" : "")
       << (p.joins == Joins::kAlone ? " [alone]" : "") << '\n';
  }
}

void print_params(std::ostream& os, const std::vector<ParamSpec>& params) {
  os << "Parameters:\n";
  if (params.empty()) {
    os << "  none\n";
    return;
  }
  std::size_t w = 0;
  for (const auto& p : params) w = std::max(w, p.name.size());
  const std::string pad(w + 6, ' ');
  for (const auto& p : params) {
    os << "  " << std::left << std::setw(static_cast<int>(w)) << p.name << "  : " << p.doc << '\n';
    os << pad << param_type_name(p.type);
    if (p.min && p.max) {
      os << ". Range: " << number(*p.min) << " - " << number(*p.max);
    } else if (p.min) {
      os << ". Range: >= " << number(*p.min);
    } else if (p.max) {
      os << ". Range: <= " << number(*p.max);
    }
    if (!p.choices.empty()) {
      os << ". Choices:";
      for (const auto& c : p.choices) os << ' ' << c;
    }
    if (!p.unit.empty()) os << ". Unit: " << p.unit;
    if (p.default_value) {
      os << ". Default: " << param_value_str(*p.default_value) << '\n';
    } else {
      os << ". Required (no default)\n";
    }
  }
}

void print_example(std::ostream& os, const NodeType& t) {
  os << "Example:\n  nodes:\n    my_" << t.name << ":\n      type: " << t.name << '\n';
  if (!t.spec.inputs().empty()) {
    os << "      inputs:\n";
    for (const auto& p : t.spec.inputs())
      os << "        " << p.name << ": <node>.<port>   # " << p.type << '\n';
  }
  bool any = false;
  for (const auto& p : t.spec.params()) {
    if (p.default_value) continue;
    if (!any) os << "      params:\n";
    any = true;
    os << "        " << p.name << ": <" << param_type_name(p.type) << ">\n";
  }
}

void inspect(std::ostream& os, const NodeType& t) {
  os << "Node type: " << t.name << '\n';
  os << "Plugin:    " << (t.plugin_path.empty() ? "(built in)" : t.plugin_path) << "\n\n";
  os << "Description:\n";
  std::istringstream doc(t.spec.doc().empty() ? "(none)" : t.spec.doc());
  for (std::string line; std::getline(doc, line);) os << "  " << line << '\n';
  os << "\nTraits:\n" << traits_text(t.spec) << '\n';
  print_ports(os, "Inputs", t.spec.inputs());
  os << '\n';
  print_ports(os, "Outputs", t.spec.outputs());
  os << '\n';
  print_params(os, t.spec.params());
  os << '\n';
  print_example(os, t);
}

}  // namespace

void add_nodes_command(CLI::App& app, int& exit_code) {
  CLI::App* cmd =
      app.add_subcommand("nodes", "List every loadable node type (and extension) with a one-line doc");
  cmd->callback([&exit_code] {
    try {
      Registry registry;
      PluginLoader loader;
      const std::vector<std::string> errors = loader.load_all(registry);
      const auto names = registry.names();
      std::size_t w = 0;
      for (const auto& n : names) w = std::max(w, n.size());
      std::cout << "Node types (" << names.size() << "):\n";
      for (const auto& n : names) {
        const NodeType* t = registry.find(n);
        std::cout << "  " << std::left << std::setw(static_cast<int>(w)) << n << "  "
                  << (t ? first_line(t->spec.doc()) : std::string()) << '\n';
      }
      const auto ext = registry.extension_names();
      if (!ext.empty()) {
        std::cout << "Extensions (" << ext.size() << "):\n";
        for (const auto& e : ext) std::cout << "  " << e << '\n';
      }
      std::cout << "Search path:";
      for (const auto& p : loader.search_path()) std::cout << ' ' << p;
      std::cout << '\n';
      if (!errors.empty()) {
        std::cerr << "Plugins that failed to load (" << errors.size() << "):\n";
        for (const auto& e : errors) std::cerr << "  " << e << '\n';
        exit_code = kExitInvalidGraph;
        return;
      }
      exit_code = kExitOk;
    } catch (...) {
      exit_code = exit_code_for(std::current_exception());
    }
  });
}

void add_inspect_command(CLI::App& app, int& exit_code) {
  auto type = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "inspect",
      "Describe a node type: doc, traits, ports with payload types, parameters with defaults, ranges, units");
  cmd->add_option("type", *type, "Node type name (see `rgbdflow nodes`)")->required()->type_name("TYPE");
  cmd->callback([type, &exit_code] {
    try {
      Registry registry;
      PluginLoader loader;
      loader.load_node_type(*type, registry);
      const NodeType* t = registry.find(*type);
      if (!t) {
        std::vector<std::string> candidates = loader.available_node_types();
        const std::string best = closest_match(*type, candidates);
        std::cerr << "error: unknown node type '" << *type << "'"
                  << (best.empty() ? "" : " (did you mean '" + best + "'?)") << "; plugin rgbdflow_node_"
                  << *type << ".so not found on the search path:";
        for (const auto& p : loader.search_path()) std::cerr << ' ' << p;
        std::cerr << '\n';
        exit_code = kExitInvalidGraph;
        return;
      }
      inspect(std::cout, *t);
      exit_code = kExitOk;
    } catch (...) {
      exit_code = exit_code_for(std::current_exception());
    }
  });
}

}  // namespace rgbdflow::cli
