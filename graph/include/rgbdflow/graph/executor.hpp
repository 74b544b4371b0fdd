// Runs a validated graph: a fixed pool of worker threads, bounded queues with
// credit-based scheduling (no worker ever waits on a full queue), input alignment,
// parallel stateless instances with in-order outputs, end-of-stream, graceful stop.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rgbdflow/graph/graph_def.hpp"
#include "rgbdflow/graph/metrics.hpp"
#include "rgbdflow/graph/registry.hpp"

namespace rgbdflow {

struct ExecutorOptions {
  int threads = 0;                                         ///< worker threads; 0 = hardware threads
  std::string output_dir = ".";                            ///< base for relative output paths of sinks
  double metrics_period_s = 1.0;                           ///< period of on_metrics callbacks
  std::function<void(const MetricsSnapshot&)> on_metrics;  ///< e.g. the progress line
  /// Output taps by "node.port" (tests, harness). Called on a worker thread.
  std::vector<std::pair<std::string, std::function<void(const Packet&)>>> taps;
  /// Extensions to run (created from the registry by name, configured by the graph).
  bool enable_extensions = true;
  /// Max steps a worker forms and runs at once for a node whose steps average under
  /// 2 us (others run one step at a time; see docs/architecture.md, "Scheduling").
  std::size_t batch = 16;
  /// Freed memory the process keeps for its next allocations instead of returning it to
  /// the kernel [MB] (glibc: mallopt M_TRIM_THRESHOLD; M_MMAP_THRESHOLD at its 32 MB
  /// maximum so that frame-sized blocks come from the heap; M_TOP_PAD up to 64 MB so that a
  /// worker thread's arena keeps its extra heaps when they fall empty). Nodes that allocate
  /// frame-sized buffers on every step (OpenCV's SIFT pyramids) otherwise have those pages
  /// unmapped and faulted in again, zeroed, on every frame (docs/benchmarks/main-job.md,
  /// "Where the CPU goes"). Process-wide, set when an Executor is constructed; 0 leaves the
  /// allocator's own policy.
  std::size_t retain_freed_mb = 256;
};

enum class RunStatus { kOk, kFailed, kInterrupted };

struct RunResult {
  RunStatus status = RunStatus::kOk;
  std::string error;                ///< first failure: "node 'x' (type t) failed at seq N: ..."
  std::vector<std::string> errors;  ///< every failure, in the order they happened (errors[0] == error)
  MetricsSnapshot metrics;
};

class Executor {
 public:
  /// Constructs every node instance (throws NodeError naming a node whose
  /// constructor failed). Extensions are configured here too.
  Executor(const GraphDef& graph, const Registry& registry, ExecutorOptions options = {});
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  /// Runs to completion (all sources finished and every queue drained), failure or stop.
  RunResult run();
  /// Asynchronous stop request (signal-safe): sources finish, queues drain, sinks flush.
  void request_stop();
  [[nodiscard]] MetricsSnapshot snapshot() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Checks the graph's extension sections and the node keys they own without creating
/// anything (Extension::check); throws GraphError. `rgbdflow validate` calls it.
void check_extensions(const GraphDef& graph, const Registry& registry);

/// Installs SIGINT/SIGTERM handlers that call request_stop() on `executor`
/// (a second signal exits immediately). Removed by the returned guard's destructor.
class SignalGuard {
 public:
  explicit SignalGuard(Executor& executor);
  ~SignalGuard();
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;
};

}  // namespace rgbdflow
