// Shared pieces of the CLI: exit codes, graph loading, error reporting.
#include <CLI/CLI.hpp>
#include <iostream>

#include "commands.hpp"
#include "rgbdflow/graph/error.hpp"
#include "rgbdflow/graph/loader.hpp"

namespace rgbdflow::cli {

const char* exit_codes_footer() {
  return "Exit codes:\n"
         "  0  success\n"
         "  1  usage error (bad command line)\n"
         "  2  invalid graph (file:line:col errors), unknown node type, plugin error or\n"
         "     output directory (--out) not writable\n"
         "  3  runtime failure (a node failed)\n"
         "  4  interrupted (SIGINT / SIGTERM)";
}

void add_graph_args(CLI::App& cmd, GraphArgs& args) {
  cmd.add_option("graph", args.file, "Graph file (YAML)")->required()->type_name("GRAPH.yaml");
  cmd.add_option("--set", args.overrides, "Override a parameter: node.param=value (repeatable)")
      ->type_name("NODE.PARAM=VALUE")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
}

GraphDef load_graph(const GraphArgs& args, Registry& registry, PluginLoader& loader) {
  LoadOptions options;
  options.overrides = args.overrides;
  options.loader = &loader;
  return load_graph_file(args.file, registry, options);
}

int exit_code_for(std::exception_ptr error) {
  try {
    std::rethrow_exception(error);
  } catch (const GraphError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << d.str() << '\n';
    if (e.diagnostics().empty()) std::cerr << "error: " << e.what() << '\n';
    const auto n = e.diagnostics().size();
    if (n > 1) std::cerr << n << " errors\n";
    return kExitInvalidGraph;
  } catch (const PluginError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitInvalidGraph;
  } catch (const NodeError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitRuntimeFailure;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitRuntimeFailure;
  } catch (...) {
    std::cerr << "error: unknown exception\n";
    return kExitRuntimeFailure;
  }
}

}  // namespace rgbdflow::cli
