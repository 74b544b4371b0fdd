// One run of a loaded graph to its end, for the benchmarks that run the real plugins
// in-process (bench_stereo, bench_mapping_accuracy): its wall time and, when it did
// not end cleanly, why. Header-only; the including target links rgbdflow_graph.
#pragma once

#include <chrono>
#include <exception>
#include <string>
#include <utility>

#include "rgbdflow/graph/executor.hpp"

namespace rgbdflow::bench {

struct GraphRun {
  bool ok = false;     ///< constructed, ran to its end, no node failed, not interrupted
  std::string error;   ///< why not, when !ok
  double seconds = 0;  ///< from construction to the end of run(), when it ran
};

inline GraphRun run_graph(const GraphDef& graph, const Registry& registry, ExecutorOptions options) {
  GraphRun out;
  const auto t0 = std::chrono::steady_clock::now();
  RunResult rr;
  try {
    Executor ex(graph, registry, std::move(options));
    rr = ex.run();
  } catch (const std::exception& e) {
    out.error = e.what();
    return out;
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.ok = rr.status == RunStatus::kOk;
  if (!out.ok) out.error = rr.error.empty() ? "interrupted" : rr.error;
  return out;
}

}  // namespace rgbdflow::bench
