// `rgbdflow`: run, validate, inspect and draw rgbdflow graphs. Each subcommand is
// registered by its own add_<name>_command() (see commands.hpp).
#include <CLI/CLI.hpp>
#include <exception>

#include "commands.hpp"

int main(int argc, char** argv) {
  using namespace rgbdflow::cli;
  CLI::App app{"rgbdflow: typed streaming dataflow graphs for RGB-D 3D mapping", "rgbdflow"};
  app.require_subcommand(1);
  app.footer(exit_codes_footer());
  int exit_code = kExitOk;

  add_run_command(app, exit_code);
  add_validate_command(app, exit_code);
  add_nodes_command(app, exit_code);
  add_inspect_command(app, exit_code);
  add_dot_command(app, exit_code);
  add_eval_command(app, exit_code);
  add_calibrate_command(app, exit_code);
  add_monitor_command(app, exit_code);
  // Further subcommands: one line each here (and their file in CMakeLists.txt).

  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) sub->footer(exit_codes_footer());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  } catch (...) {
    return exit_code_for(std::current_exception());
  }
  return exit_code;
}
