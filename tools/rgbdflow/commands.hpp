// The `rgbdflow` command line: one registration function per subcommand, each in its
// own cmd_<name>.cpp, called from main.cpp. A subcommand's callback stores its result
// in `exit_code`; exceptions escaping a callback are classified by exit_code_for().
//
// Adding a subcommand: write cmd_<name>.cpp defining add_<name>_command(), add the
// file to tools/rgbdflow/CMakeLists.txt, and one call in main.cpp.
#pragma once

#include <exception>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace rgbdflow {
class Registry;
class PluginLoader;
struct GraphDef;
}  // namespace rgbdflow

namespace rgbdflow::cli {

/// Process exit codes (documented in every --help footer).
enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 1,           ///< bad command line
  kExitInvalidGraph = 2,    ///< invalid graph file, unknown node type, plugin error, --out not writable
  kExitRuntimeFailure = 3,  ///< a node failed while running
  kExitInterrupted = 4,     ///< stopped by SIGINT / SIGTERM
};

/// The footer text listing the exit codes.
const char* exit_codes_footer();

// Subcommands of this tool (cmd_graph.cpp: run, validate, dot; cmd_nodes.cpp: nodes, inspect).
void add_run_command(CLI::App& app, int& exit_code);
void add_validate_command(CLI::App& app, int& exit_code);
void add_dot_command(CLI::App& app, int& exit_code);
void add_nodes_command(CLI::App& app, int& exit_code);
void add_inspect_command(CLI::App& app, int& exit_code);
// Subcommands written elsewhere (cmd_eval.cpp, cmd_calibrate.cpp, cmd_monitor.cpp).
void add_eval_command(CLI::App& app, int& exit_code);
void add_calibrate_command(CLI::App& app, int& exit_code);
void add_monitor_command(CLI::App& app, int& exit_code);

/// GRAPH.yaml plus its `--set node.param=value` overrides, shared by graph commands.
struct GraphArgs {
  std::string file;
  std::vector<std::string> overrides;
};
/// Adds the positional GRAPH and the repeatable --set option to `cmd`.
void add_graph_args(CLI::App& cmd, GraphArgs& args);
/// Loads and validates the graph, loading plugins on demand (throws GraphError).
GraphDef load_graph(const GraphArgs& args, Registry& registry, PluginLoader& loader);

/// Prints what `error` says (every diagnostic of a GraphError on its own line) to
/// stderr and returns the matching exit code.
int exit_code_for(std::exception_ptr error);

}  // namespace rgbdflow::cli
