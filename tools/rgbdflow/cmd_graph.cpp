// `rgbdflow run | validate | dot`: the commands that take a graph file.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/io/atomic_file.hpp"
#include "rgbdflow/graph/log.hpp"
#include "rgbdflow/summary.hpp"
#include "rgbdflow/graph/registry.hpp"

namespace rgbdflow::cli {
namespace {

std::string dot_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

/// One line for a node key an extension owns: `frame: rgbdflow/frames` or `frame: {topic: t, depth: 2}`.
std::string flat(const ConfigValue& v) {
  if (v.kind == ConfigValue::Kind::kScalar) return v.text;
  std::string out;
  for (const auto& [k, item] : v.items) out += (out.empty() ? "" : ", ") + k + ": " + flat(item);
  for (const auto& item : v.list) out += (out.empty() ? "" : ", ") + flat(item);
  return v.kind == ConfigValue::Kind::kMap    ? "{" + out + "}"
         : v.kind == ConfigValue::Kind::kList ? "[" + out + "]"
                                              : out;
}

/// Graphviz DOT of a validated graph: nodes with types (sources and sinks shaped),
/// edges with port names and non-default queues, the entries of node keys extensions
/// own as dashed notes.
std::string to_dot(const GraphDef& graph, const Registry& registry) {
  std::ostringstream s;
  s << "digraph \"" << dot_escape(graph.name.empty() ? "graph" : graph.name) << "\" {\n";
  s << "  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n  edge [fontname=\"Helvetica\", "
       "fontsize=10];\n";
  for (const auto& n : graph.nodes) {
    std::string label = dot_escape(n.name) + "\\n(" + dot_escape(n.type) + ")";
    if (n.parallel > 1) label += "\\nx" + std::to_string(n.parallel);
    const NodeType* t = registry.find(n.type);
    const char* shape = !t                    ? ""
                        : t->spec.is_sink()   ? ", shape=house"
                        : t->spec.is_source() ? ", shape=invhouse"
                                              : "";
    s << "  \"" << dot_escape(n.name) << "\" [label=\"" << label << "\"" << shape << "];\n";
  }
  const EdgeDef defaults;
  for (const auto& e : graph.edges) {
    std::string label = dot_escape(e.from_port + " -> " + e.to_port);
    std::string extra = e.policy != defaults.policy ? queue_policy_name(e.policy) : "";
    if (e.queue != defaults.queue) extra += (extra.empty() ? "queue " : ", queue ") + std::to_string(e.queue);
    if (!extra.empty()) label += "\\n" + dot_escape(extra);
    s << "  \"" << dot_escape(e.from_node) << "\" -> \"" << dot_escape(e.to_node) << "\" [label=\"" << label
      << "\"];\n";
  }
  std::size_t notes = 0;
  for (const auto& [ext, ctx] : graph.extensions)
    for (const auto& section : ctx.sections)
      for (const auto& [entry, value] : section.value.items) {
        s << "  \"note_" << notes << "\" [label=\""
          << dot_escape(ext + " " + section.key + ": " + flat(value)) << "\", shape=note, style=dashed];\n";
        s << "  \"" << dot_escape(section.node) << "\" -> \"note_" << notes++ << "\" [label=\""
          << dot_escape(entry) << "\", style=dashed];\n";
      }
  s << "}\n";
  return s.str();
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long total = std::lround(s);
  char buf[32];
  if (total >= 3600) {
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", total / 3600, (total / 60) % 60, total % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ld:%02ld", total / 60, total % 60);
  }
  return buf;
}

// "done/total, rate, lag, ETA" on one terminal line, rewritten in place. The rate is in
// frames (steps) per second of one node: the graph's source, or the node named with
// --rate-node; the lag is the graph's source lag (MetricsSnapshot::lag_ms: how far
// behind its source frame the latest consumed message is). Warnings go through print_warning(): the line is
// cleared, the warning printed on its own line and the progress line drawn again below it.
class ProgressLine {
 public:
  explicit ProgressLine(std::string rate_node) : rate_node_(std::move(rate_node)) {}

  void update(const MetricsSnapshot& m) {
    // ETA from the sources' progress; the rate shown is the rate node's.
    const double source_rate = m.elapsed_s > 0 ? static_cast<double>(m.source_done) / m.elapsed_s : 0.0;
    double rate = source_rate;
    if (!source_) {
      for (const auto& n : m.nodes)
        if (n.name == rate_node_) rate = m.elapsed_s > 0 ? static_cast<double>(n.steps) / m.elapsed_s : 0.0;
    }
    char line[200];
    if (m.source_total >= 0) {
      const auto total = static_cast<std::uint64_t>(m.source_total);
      const std::uint64_t done = std::min(m.source_done, total);
      const double left = static_cast<double>(total - done);
      const double pct = total > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0;
      const std::string eta = left <= 0         ? "0:00"
                              : source_rate > 0 ? format_duration(left / source_rate)
                                                : "?";
      std::snprintf(line, sizeof line,
                    "%s: %llu/%llu frames (%.0f%%), %s %.1f frames/s, lag %.0f ms, elapsed %s, ETA %s",
                    m.graph.c_str(), static_cast<unsigned long long>(done),
                    static_cast<unsigned long long>(total), pct, rate_node_.c_str(), rate, m.lag_ms,
                    format_duration(m.elapsed_s).c_str(), eta.c_str());
    } else {
      std::snprintf(line, sizeof line, "%s: %llu frames, %s %.1f frames/s, lag %.0f ms, elapsed %s",
                    m.graph.c_str(), static_cast<unsigned long long>(m.source_done), rate_node_.c_str(), rate,
                    m.lag_ms, format_duration(m.elapsed_s).c_str());
    }
    std::lock_guard<std::mutex> lock(mutex_);
    line_ = line;
    std::fprintf(stderr, "\r\033[K%s", line_.c_str());
    std::fflush(stderr);
    shown_ = true;
  }
  /// A warning line: clears the progress line, prints the warning, redraws.
  void warn(const std::string& warning) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (shown_) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "%s\n", warning.c_str());
    if (shown_) std::fprintf(stderr, "%s", line_.c_str());
    std::fflush(stderr);
  }
  void finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (shown_) std::fprintf(stderr, "\r\033[K");
    shown_ = false;
  }
  /// True when the rate node is the graph's only source (its rate = the sources' progress).
  void set_is_source(bool source) { source_ = source; }

 private:
  std::mutex mutex_;
  std::string rate_node_;
  std::string line_;
  bool shown_ = false;
  bool source_ = true;
};

constexpr long kMaxThreads = 1024;

// `--threads`: an integer in [0, kMaxThreads], said in those words when it is not.
CLI::Validator threads_validator() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long n = std::strtol(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || errno == ERANGE || n < 0 || n > kMaxThreads)
          return "'" + text +
                 "' is not a thread count: expected an integer from 0 (one worker per hardware " +
                 "thread) to " + std::to_string(kMaxThreads);
        return {};
      },
      "0.." + std::to_string(kMaxThreads), "threads");
}

/// The node the progress rate is measured on: `named` if given (must exist), else
/// the graph's first source in file order.
std::string rate_node_of(const GraphDef& graph, const Registry& registry, const std::string& named,
                         bool& is_only_source) {
  int sources = 0;
  std::string first;
  for (const auto& n : graph.nodes) {
    const NodeType* t = registry.find(n.type);
    if (t != nullptr && t->spec.is_source()) {
      if (sources++ == 0) first = n.name;
    }
  }
  if (!named.empty()) {
    const bool found = std::any_of(graph.nodes.begin(), graph.nodes.end(),
                                   [&](const NodeDef& n) { return n.name == named; });
    if (!found) throw std::invalid_argument("--rate-node: the graph has no node '" + named + "'");
    is_only_source = sources == 1 && named == first;
    return named;
  }
  is_only_source = sources == 1;
  return first.empty() ? "sources" : first;
}

struct RunArgs {
  GraphArgs graph;
  std::string out = ".";
  int threads = 0;
  bool quiet = false;
  std::string rate_node;  ///< progress rate of this node ("" = the source)
};

int run_graph(const RunArgs& args) {
  Registry registry;
  PluginLoader loader;
  const GraphDef graph = load_graph(args.graph, registry, loader);
  // Before the first frame: a sink must not find out at the end of the run.
  if (const io::IoResult r = io::check_writable_dir(args.out); !r) {
    std::cerr << "error: " << r.error << '\n';
    return kExitInvalidGraph;
  }
  ExecutorOptions options;
  options.threads = args.threads;
  options.output_dir = args.out;
  bool only_source = true;
  std::string rate_node;
  try {
    rate_node = rate_node_of(graph, registry, args.rate_node, only_source);
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitUsage;
  }
  auto progress = std::make_shared<ProgressLine>(rate_node);
  progress->set_is_source(only_source);
  struct RestoreWarnings {
    bool active = false;
    ~RestoreWarnings() {
      if (active) set_warning_handler({});
    }
  } restore;
  if (!args.quiet && ::isatty(STDERR_FILENO)) {
    options.on_metrics = [progress](const MetricsSnapshot& m) { progress->update(m); };
    set_warning_handler([progress](const std::string& line) { progress->warn(line); });
    restore.active = true;
  }
  Executor executor(graph, registry, std::move(options));
  RunResult result;
  {
    SignalGuard guard(executor);
    result = executor.run();
  }
  progress->finish();
  if (!args.quiet) std::cout << summary_table(result.metrics) << std::flush;
  switch (result.status) {
    case RunStatus::kOk:
      return kExitOk;
    case RunStatus::kFailed:
      if (result.errors.empty()) std::cerr << "error: the graph failed\n";
      if (result.errors.size() > 1) std::cerr << "error: " << result.errors.size() << " nodes failed:\n";
      for (const std::string& e : result.errors) std::cerr << "error: " << e << '\n';
      return kExitRuntimeFailure;
    case RunStatus::kInterrupted:
      std::cerr << "interrupted" << (result.error.empty() ? "" : ": " + result.error) << '\n';
      return kExitInterrupted;
  }
  return kExitRuntimeFailure;
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "Validate and run a graph; print a metrics table at the end");
  add_graph_args(*cmd, args->graph);
  cmd->add_option("--out,-o", args->out, "Directory for the outputs of sinks (relative paths)")
      ->type_name("DIR")
      ->capture_default_str();
  cmd->add_option("--threads,-j", args->threads,
                  "Worker threads, 0 to " + std::to_string(kMaxThreads) + " (0: one per hardware thread)")
      ->type_name("N")
      ->check(threads_validator())
      ->capture_default_str();
  cmd->add_option("--rate-node", args->rate_node,
                  "Node whose frames/s the progress line shows (default: the graph's source)")
      ->type_name("NODE");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress line and no metrics table");
  cmd->callback([args, &exit_code] {
    try {
      exit_code = run_graph(*args);
    } catch (...) {
      exit_code = exit_code_for(std::current_exception());
    }
  });
}

void add_validate_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<GraphArgs>();
  CLI::App* cmd = app.add_subcommand(
      "validate", "Check a graph file (schema, node types, ports, parameters, edges) without running it");
  add_graph_args(*cmd, *args);
  cmd->callback([args, &exit_code] {
    try {
      Registry registry;
      PluginLoader loader;
      const GraphDef graph = load_graph(*args, registry, loader);
      check_extensions(graph, registry);  // e.g. DDS options, without a participant
      std::cout << args->file << ": ok: graph '" << graph.name << "', " << graph.nodes.size() << " nodes, "
                << graph.edges.size() << " edges";
      for (const auto& [name, ctx] : graph.extensions) {
        std::cout << ", extension '" << name << "'";
        if (!ctx.sections.empty()) std::cout << " (" << ctx.sections.size() << " node sections)";
      }
      std::cout << '\n';
      exit_code = kExitOk;
    } catch (...) {
      exit_code = exit_code_for(std::current_exception());
    }
  });
}

void add_dot_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<GraphArgs>();
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("dot", "Print a graph as Graphviz DOT (e.g. | dot -Tpng -o graph.png)");
  add_graph_args(*cmd, *args);
  cmd->add_option("--output,-o", *out, "Write to FILE instead of stdout")->type_name("FILE");
  cmd->callback([args, out, &exit_code] {
    try {
      Registry registry;
      PluginLoader loader;
      const GraphDef graph = load_graph(*args, registry, loader);
      const std::string dot = to_dot(graph, registry);
      if (out->empty()) {
        std::cout << dot;
      } else {
        if (const io::IoResult r = io::write_file_atomic(*out, dot); !r) {
          std::cerr << "error: " << r.error << '\n';
          exit_code = kExitUsage;
          return;
        }
      }
      exit_code = kExitOk;
    } catch (...) {
      exit_code = exit_code_for(std::current_exception());
    }
  });
}

}  // namespace rgbdflow::cli
