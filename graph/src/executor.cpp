// The executor: builds the run-time graph (nodes, edges, taps, extensions, node
// instances) from a validated GraphDef and runs it with a fixed pool of workers and a
// supervisor (see executor_impl.hpp for where each part lives).
#include <algorithm>
#include <map>
#include <thread>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "executor_impl.hpp"
#include "rgbdflow/graph/log.hpp"

namespace rgbdflow {

using namespace detail;

void Executor::Impl::build(const Registry& registry) {
  std::map<std::string, NodeRt*> by_name;
  for (const NodeDef& def : graph.nodes) {
    const NodeType* type = registry.find(def.type);
    if (type == nullptr) throw GraphError({{def.loc, "unknown node type '" + def.type + "'"}});
    auto n = std::make_unique<NodeRt>();
    n->def = &def;
    n->m.name = def.name;
    n->m.type = def.type;
    n->type = type;
    n->spec = &type->spec;
    n->source = type->spec.is_source();
    n->frame = def.name;
    n->in_edges.assign(type->spec.inputs().size(), nullptr);
    n->out_edges.resize(type->spec.outputs().size());
    n->taps.resize(type->spec.outputs().size());
    n->views.resize(type->spec.inputs().size());
    by_name[def.name] = n.get();
    nodes.push_back(std::move(n));
  }
  for (const EdgeDef& def : graph.edges) {
    auto e = std::make_unique<EdgeRt>();
    e->def = &def;
    e->from = by_name.at(def.from_node);
    e->to = by_name.at(def.to_node);
    const PortSpec* out = e->from->spec->find_output(def.from_port);
    const PortSpec* in = e->to->spec->find_input(def.to_port);
    if (!out || !in)
      throw GraphError({{def.loc, "edge " + def.from_node + "." + def.from_port + " -> " + def.to_node + "." +
                                      def.to_port + " names an unknown port"}});
    e->from_port = static_cast<int>(out - e->from->spec->outputs().data());
    e->to_port = static_cast<int>(in - e->to->spec->inputs().data());
    e->policy = def.policy;
    e->capacity = def.policy == QueuePolicy::kLatest ? 1 : std::max<std::size_t>(1, def.queue);
    e->m.from = def.from_node + "." + def.from_port;
    e->m.to = def.to_node + "." + def.to_port;
    e->m.capacity = e->capacity;
    e->from->out_edges[e->from_port].push_back(e.get());
    if (e->policy != QueuePolicy::kBlock) e->from->lossy_output = true;
    e->to->in_edges[e->to_port] = e.get();
    edges.push_back(std::move(e));
  }
  // Source lag: the sources upstream of each edge (the graph is a DAG).
  std::map<const NodeRt*, std::vector<const NodeRt*>> upstream;
  std::function<const std::vector<const NodeRt*>&(const NodeRt*)> sources_of =
      [&](const NodeRt* n) -> const std::vector<const NodeRt*>& {
    if (auto it = upstream.find(n); it != upstream.end()) return it->second;
    std::vector<const NodeRt*> found;
    if (n->source) found.push_back(n);
    for (const EdgeRt* in : n->in_edges)
      if (in)
        for (const NodeRt* s : sources_of(in->from))
          if (std::find(found.begin(), found.end(), s) == found.end()) found.push_back(s);
    return upstream[n] = std::move(found);
  };
  for (auto& e : edges) e->origins = sources_of(e->from);
  for (auto& n : nodes) {
    int connected = 0;
    for (std::size_t i = 0; i < n->in_edges.size(); ++i) {
      if (n->in_edges[i]) {
        ++connected;
        n->single_input = static_cast<int>(i);
      }
    }
    if (connected != 1) n->single_input = -1;
    for (std::size_t i = 0; i < n->in_edges.size(); ++i) {
      detail::InputView& v = n->views[i];
      EdgeRt* e = n->in_edges[i];
      v.optional = n->spec->inputs()[i].optional;
      v.alone = n->spec->inputs()[i].joins == Joins::kAlone;
      if (e) {
        v.queue = &e->queue;
        v.dropped_unmatched = &e->m.dropped_unmatched;
        v.late = &e->m.late;
      }
    }
  }
  // Output taps of tests and tools, then those extensions ask for (configured before
  // any node is constructed).
  auto add_tap = [&](const std::string& node, const std::string& port, std::function<void(const Packet&)> fn,
                     const std::string& who) {
    auto it = by_name.find(node);
    if (it == by_name.end()) throw std::invalid_argument(who + ": expected node.port of this graph");
    const PortSpec* p = it->second->spec->find_output(port);
    if (!p) throw std::invalid_argument(who + ": node has no output '" + port + "'");
    it->second->taps[static_cast<std::size_t>(p - it->second->spec->outputs().data())].push_back(
        std::move(fn));
  };
  for (auto& [where, fn] : options.taps) {
    const auto dot = where.find('.');
    add_tap(dot == std::string::npos ? "" : where.substr(0, dot), where.substr(dot + 1), fn,
            "tap '" + where + "'");
  }
  for (const auto& [name, ctx] : graph.extensions) {
    if (!options.enable_extensions) break;
    const ExtensionType* type = registry.find_extension(name);
    if (type == nullptr) throw GraphError({{ctx.loc, "extension '" + name + "' is not loaded"}});
    extensions.push_back(type->create());
    extensions.back()->configure(ctx);
    for (auto& t : extensions.back()->taps()) {
      try {
        add_tap(
            t.node, t.port, [tap = t.tap](const Packet& p) { tap->on_packet(p); },
            "extension '" + name + "'");
      } catch (const std::invalid_argument& e) {
        throw GraphError({{t.loc, e.what()}});
      }
    }
  }
  for (auto& n : nodes) {
    const int count = std::max(1, n->def->parallel);
    for (int i = 0; i < count; ++i) {
      NodeConfig cfg;
      cfg.name = n->def->name;
      cfg.type = n->def->type;
      cfg.params = n->def->params;
      cfg.output_dir = options.output_dir;
      cfg.instance = i;
      cfg.instances = count;
      for (std::size_t k = 0; k < n->in_edges.size(); ++k)
        if (n->in_edges[k]) cfg.connected_inputs.push_back(n->spec->inputs()[k].name);
      try {
        n->instances.push_back(n->type->create(cfg));
      } catch (const std::exception& e) {
        throw NodeError(n->def->name, n->def->type, 0, false,
                        std::string("construction failed: ") + e.what());
      }
      n->free_instances.push_back(count - 1 - i);
    }
  }
}

namespace {

/// ExecutorOptions::retain_freed_mb: glibc returns the top of a heap to the kernel past
/// M_TRIM_THRESHOLD (a worker thread's arena by madvise), serves blocks past
/// M_MMAP_THRESHOLD by mmap / munmap, and unmaps a worker thread's extra heap (an arena
/// grows in heaps of at most 64 MB) as soon as it is entirely free, whatever the trim
/// threshold, unless M_TOP_PAD asks it to keep that much. A buffer of several MB freed
/// and allocated again on every frame is then faulted in (and zeroed by the kernel) page
/// by page each time: OpenCV's SIFT on the doubled image frees and takes back about 70 MB
/// per frame, more than one heap.
void retain_freed_memory(std::size_t mb) {
#if defined(__GLIBC__)
  if (mb == 0) return;
  constexpr int kMmapThresholdMax = 32 * 1024 * 1024;  // glibc's maximum on 64-bit
  constexpr int kHeapMax = 2 * kMmapThresholdMax;      // a thread arena's heap size (64-bit)
  const auto bytes = static_cast<int>(std::min<std::size_t>(mb, 2047) * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, bytes);
  mallopt(M_MMAP_THRESHOLD, std::min(bytes, kMmapThresholdMax));
  mallopt(M_TOP_PAD, std::min(bytes, kHeapMax));
#else
  (void)mb;
#endif
}

}  // namespace

Executor::Executor(const GraphDef& graph, const Registry& registry, ExecutorOptions options)
    : impl_(std::make_unique<Impl>(graph, std::move(options))) {
  retain_freed_memory(impl_->options.retain_freed_mb);
  impl_->build(registry);
}

Executor::~Executor() { forget_signal_target(this); }

void Executor::request_stop() { impl_->stop_flag.store(true); }

MetricsSnapshot Executor::snapshot() const {
  std::lock_guard lk(impl_->mu);
  return impl_->snapshot_locked(true);
}

RunResult Executor::run() {
  Impl& im = *impl_;
  im.start = Clock::now();
  im.last_snapshot = im.start;
  {
    std::lock_guard lk(im.mu);
    if (im.nodes.empty()) im.all_done = true;
    for (auto& n : im.nodes) im.enqueue(n.get(), false);
  }
  const int threads = im.options.threads > 0
                          ? im.options.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> workers;
  workers.reserve(static_cast<std::size_t>(threads));
  im.worker_states.resize(static_cast<std::size_t>(threads));
  for (int i = 0; i < threads; ++i)
    workers.emplace_back([&im, i] { im.worker(im.worker_states[static_cast<std::size_t>(i)]); });
  im.supervise();
  for (auto& t : workers) t.join();

  RunResult result;
  {
    std::lock_guard lk(im.mu);
    result.metrics = im.snapshot_locked(true);
    result.errors = im.errors;
    if (!im.errors.empty()) result.error = im.errors.front();
  }
  im.publish_metrics(result.metrics);
  for (auto& ext : im.extensions) {
    try {
      ext->on_stop();
    } catch (const std::exception& e) {
      print_warning(std::string("warning: extension stop failed: ") + e.what());
    }
  }
  result.status = !result.error.empty() ? RunStatus::kFailed
                  : im.interrupted      ? RunStatus::kInterrupted
                                        : RunStatus::kOk;
  return result;
}

void check_extensions(const GraphDef& graph, const Registry& registry) {
  std::vector<Diagnostic> diags;
  for (const auto& [name, ctx] : graph.extensions) {
    const ExtensionType* type = registry.find_extension(name);
    if (type == nullptr) {
      diags.push_back({ctx.loc, "extension '" + name + "' is not loaded"});
      continue;
    }
    try {
      type->create()->check(ctx);
    } catch (const GraphError& e) {
      diags.insert(diags.end(), e.diagnostics().begin(), e.diagnostics().end());
    }
  }
  if (!diags.empty()) throw GraphError(std::move(diags));
}

}  // namespace rgbdflow
