// Runtime overhead: an 8-node chain and a diamond with a join, empty node bodies and
// small messages, through rgbdflow and through oneTBB flow_graph in the same run.
// Prints messages/s, per-hop latency p50/p99 and the ratios.
//
//   bench_graph [--messages N] [--threads T] [--latency-messages M] [--period-us P] [--work-us W]
//
// --work-us W gives every relay and the join a body that spins W us per message (in
// both frameworks): how the schedulers spread real work over the threads.
// Throughput: the source emits N messages as fast as it may; rate = N / wall time
// until the sink has seen the last. Latency: the source emits one message every P us
// (busy-wait pacing), stamped with the steady clock; the sink records now - stamp;
// per-hop = end-to-end / hops. Both frameworks carry the same rgbdflow::Packet.
#include <tbb/flow_graph.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/registry.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using rgbdflow::Header;
using rgbdflow::Packet;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

void spin_until(std::int64_t t_ns) {
  while (now_ns() < t_ns) {
  }
}

std::int64_t g_work_ns = 0;  // body work per relay/join step (--work-us)
void body_work() {
  if (g_work_ns > 0) spin_until(now_ns() + g_work_ns);
}

/// Latency samples of one run (sink side). Single consumer: the sink is serial.
struct Samples {
  std::vector<std::int64_t> ns;
  std::atomic<std::uint64_t> received{0};
  void reset(std::size_t n) {
    ns.clear();
    ns.reserve(n);
    received = 0;
  }
  [[nodiscard]] double quantile_us(double q) {
    if (ns.empty()) return 0;
    std::sort(ns.begin(), ns.end());
    return static_cast<double>(ns[static_cast<std::size_t>(q * static_cast<double>(ns.size() - 1))]) * 1e-3;
  }
};
Samples g_samples;

// --- rgbdflow nodes ---------------------------------------------------------------

class Source : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Output<std::int64_t> kOut{"out", ""};
  static void describe(rgbdflow::NodeSpec& s) {
    s.traits(rgbdflow::kSource).output(kOut);
    s.param("count", 1000, "");
    s.param("period_us", 0.0, "");
  }
  explicit Source(const rgbdflow::NodeConfig& c)
      : count_(c.params.get<std::int64_t>("count")), period_ns_(c.params.get<double>("period_us") * 1e3) {}
  void process(rgbdflow::Context& ctx) override {
    const auto seq = static_cast<std::int64_t>(ctx.header().seq);
    if (seq >= count_) {
      ctx.finish();
      return;
    }
    if (period_ns_ > 0) {
      if (seq == 0) t0_ = now_ns();
      spin_until(t0_ + static_cast<std::int64_t>(period_ns_ * static_cast<double>(seq)));
    }
    Header h = ctx.header();
    h.stamp_ns = now_ns();
    ctx.emit(kOut, std::make_shared<const std::int64_t>(seq), h);
  }

 private:
  std::int64_t count_;
  double period_ns_;
  std::int64_t t0_ = 0;
};

class Relay : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<std::int64_t> kIn{"in", ""};
  static constexpr rgbdflow::Output<std::int64_t> kOut{"out", ""};
  static void describe(rgbdflow::NodeSpec& s) { s.input(kIn).output(kOut); }
  explicit Relay(const rgbdflow::NodeConfig&) {}
  void process(rgbdflow::Context& ctx) override {
    body_work();
    ctx.emit(kOut, ctx.get(kIn), ctx.header_of(kIn));
  }
};

class Join : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<std::int64_t> kA{"a", ""};
  static constexpr rgbdflow::Input<std::int64_t> kB{"b", ""};
  static constexpr rgbdflow::Output<std::int64_t> kOut{"out", ""};
  static void describe(rgbdflow::NodeSpec& s) { s.input(kA).input(kB).output(kOut); }
  explicit Join(const rgbdflow::NodeConfig&) {}
  void process(rgbdflow::Context& ctx) override {
    body_work();
    ctx.emit(kOut, ctx.get(kA), ctx.header_of(kA));
  }
};

class Sink : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<std::int64_t> kIn{"in", ""};
  static void describe(rgbdflow::NodeSpec& s) { s.traits(rgbdflow::kSink).input(kIn); }
  explicit Sink(const rgbdflow::NodeConfig&) {}
  void process(rgbdflow::Context& ctx) override {
    const std::int64_t latency = now_ns() - ctx.header_of(kIn).stamp_ns;
    if (g_samples.ns.size() < g_samples.ns.capacity()) g_samples.ns.push_back(latency);
    g_samples.received.fetch_add(1, std::memory_order_relaxed);
  }
};

rgbdflow::GraphDef make_graph(const rgbdflow::Registry& reg, bool diamond, std::int64_t count,
                              double period_us) {
  rgbdflow::GraphDef g;
  g.name = diamond ? "diamond" : "chain8";
  auto add = [&](const std::string& name, const std::string& type,
                 std::map<std::string, rgbdflow::ParamValue> p = {}) {
    rgbdflow::NodeDef d;
    d.name = name;
    d.type = type;
    std::map<std::string, rgbdflow::ParamValue> values;
    for (const auto& ps : reg.find(type)->spec.params()) values[ps.name] = *ps.default_value;
    for (auto& [k, v] : p) values[k] = v;
    d.params = rgbdflow::Params(values);
    g.nodes.push_back(d);
  };
  auto edge = [&](const std::string& a, const std::string& ap, const std::string& b, const std::string& bp) {
    rgbdflow::EdgeDef e;
    e.from_node = a;
    e.from_port = ap;
    e.to_node = b;
    e.to_port = bp;
    g.edges.push_back(e);
  };
  add("src", "source", {{"count", count}, {"period_us", period_us}});
  if (!diamond) {
    std::string prev = "src";
    for (int i = 0; i < 6; ++i) {
      const std::string name = "relay" + std::to_string(i);
      add(name, "relay");
      edge(prev, "out", name, "in");
      prev = name;
    }
    add("sink", "sink");
    edge(prev, "out", "sink", "in");
  } else {
    add("left", "relay");
    add("right", "relay");
    add("join", "join");
    add("sink", "sink");
    edge("src", "out", "left", "in");
    edge("src", "out", "right", "in");
    edge("left", "out", "join", "a");
    edge("right", "out", "join", "b");
    edge("join", "out", "sink", "in");
  }
  return g;
}

double run_rgbdflow(const rgbdflow::Registry& reg, bool diamond, std::int64_t count, double period_us,
                    int threads) {
  const auto g = make_graph(reg, diamond, count, period_us);
  rgbdflow::ExecutorOptions o;
  o.threads = threads;
  o.metrics_period_s = 3600;
  rgbdflow::Executor ex(g, reg, o);
  const auto t0 = Clock::now();
  const auto r = ex.run();
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (r.status != rgbdflow::RunStatus::kOk || g_samples.received != static_cast<std::uint64_t>(count)) {
    std::fprintf(stderr, "rgbdflow run failed: %s (received %llu)\n", r.error.c_str(),
                 static_cast<unsigned long long>(g_samples.received.load()));
    std::exit(1);
  }
  return s;
}

// --- oneTBB flow_graph, same topologies ------------------------------------------

double run_tbb(bool diamond, std::int64_t count, double period_us, int threads) {
  namespace flow = tbb::flow;
  tbb::task_arena arena(threads);
  double seconds = 0;
  arena.execute([&] {
    flow::graph g;
    std::int64_t next = 0;
    std::int64_t t0 = 0;
    flow::input_node<Packet> src(g, [&](tbb::flow_control& fc) -> Packet {
      if (next >= count) {
        fc.stop();
        return {};
      }
      if (period_us > 0) {
        if (next == 0) t0 = now_ns();
        spin_until(t0 + static_cast<std::int64_t>(period_us * 1e3 * static_cast<double>(next)));
      }
      Header h;
      h.seq = static_cast<std::uint64_t>(next);
      h.stamp_ns = now_ns();
      h.frame_id = "src";
      return rgbdflow::make_packet<std::int64_t>(h, std::make_shared<const std::int64_t>(next++));
    });
    auto relay_body = [](const Packet& p) {
      body_work();
      return p;
    };
    flow::function_node<Packet, flow::continue_msg> sink(g, flow::serial, [](const Packet& p) {
      const std::int64_t latency = now_ns() - p.header().stamp_ns;
      if (g_samples.ns.size() < g_samples.ns.capacity()) g_samples.ns.push_back(latency);
      g_samples.received.fetch_add(1, std::memory_order_relaxed);
      return flow::continue_msg();
    });
    std::vector<std::unique_ptr<flow::function_node<Packet, Packet>>> relays;
    using Tuple = std::tuple<Packet, Packet>;
    auto key = [](const Packet& p) { return p.header().seq; };
    std::unique_ptr<flow::join_node<Tuple, flow::key_matching<std::uint64_t>>> join;
    std::unique_ptr<flow::function_node<Tuple, Packet>> join_body;
    if (!diamond) {
      for (int i = 0; i < 6; ++i)
        relays.push_back(std::make_unique<flow::function_node<Packet, Packet>>(g, flow::serial, relay_body));
      flow::make_edge(src, *relays[0]);
      for (int i = 0; i + 1 < 6; ++i) flow::make_edge(*relays[i], *relays[i + 1]);
      flow::make_edge(*relays[5], sink);
    } else {
      for (int i = 0; i < 2; ++i)
        relays.push_back(std::make_unique<flow::function_node<Packet, Packet>>(g, flow::serial, relay_body));
      join = std::make_unique<flow::join_node<Tuple, flow::key_matching<std::uint64_t>>>(g, key, key);
      join_body = std::make_unique<flow::function_node<Tuple, Packet>>(g, flow::serial, [](const Tuple& t) {
        body_work();
        return std::get<0>(t);
      });
      flow::make_edge(src, *relays[0]);
      flow::make_edge(src, *relays[1]);
      flow::make_edge(*relays[0], flow::input_port<0>(*join));
      flow::make_edge(*relays[1], flow::input_port<1>(*join));
      flow::make_edge(*join, *join_body);
      flow::make_edge(*join_body, sink);
    }
    const auto start = Clock::now();
    src.activate();
    g.wait_for_all();
    seconds = std::chrono::duration<double>(Clock::now() - start).count();
  });
  if (g_samples.received != static_cast<std::uint64_t>(count)) {
    std::fprintf(stderr, "tbb run lost messages\n");
    std::exit(1);
  }
  return seconds;
}

struct Figures {
  double rate = 0;
  double hop_p50_us = 0;
  double hop_p99_us = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::int64_t messages = 500000;
  std::int64_t latency_messages = 20000;
  double period_us = 50;
  int threads = 2;
  std::string only;  // profile one framework: "rgbdflow" or "tbb" (chain, throughput only)
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--only") {
      only = argv[i + 1];
      continue;
    }
    if (a == "--messages")
      messages = std::stoll(argv[i + 1]);
    else if (a == "--latency-messages")
      latency_messages = std::stoll(argv[i + 1]);
    else if (a == "--period-us")
      period_us = std::stod(argv[i + 1]);
    else if (a == "--threads")
      threads = std::stoi(argv[i + 1]);
    else if (a == "--work-us")
      g_work_ns = static_cast<std::int64_t>(std::stod(argv[i + 1]) * 1e3);
    else {
      std::fprintf(
          stderr,
          "usage: %s [--messages N] [--latency-messages M] [--period-us P] [--threads T] [--work-us W]\n",
          argv[0]);
      return 1;
    }
  }
  rgbdflow::Registry reg;
  reg.add_node<Source>("source");
  reg.add_node<Relay>("relay");
  reg.add_node<Join>("join");
  reg.add_node<Sink>("sink");

  if (!only.empty()) {
    g_samples.reset(0);
    const double t =
        only == "tbb" ? run_tbb(false, messages, 0, threads) : run_rgbdflow(reg, false, messages, 0, threads);
    std::printf("%s chain8: %.0f messages/s\n", only.c_str(), static_cast<double>(messages) / t);
    return 0;
  }
  std::printf(
      "rgbdflow vs oneTBB flow_graph: %lld messages (throughput), %lld at one per %.0f us (latency), %d "
      "threads, %.1f us of work per relay/join step\n",
      static_cast<long long>(messages), static_cast<long long>(latency_messages), period_us, threads,
      static_cast<double>(g_work_ns) * 1e-3);
  std::printf("%-8s %-10s %14s %12s %12s\n", "topology", "framework", "messages/s", "hop p50 us",
              "hop p99 us");
  for (bool diamond : {false, true}) {
    // Hops a message crosses source -> sink: chain 7 edges; diamond 3 (src->relay->join->sink).
    const double hops = diamond ? 3.0 : 7.0;
    Figures ours, tbb;
    for (int rep = 0; rep < 2; ++rep) {  // best of two, alternating, to even out noise
      g_samples.reset(0);
      ours.rate = std::max(ours.rate,
                           static_cast<double>(messages) / run_rgbdflow(reg, diamond, messages, 0, threads));
      g_samples.reset(0);
      tbb.rate = std::max(tbb.rate, static_cast<double>(messages) / run_tbb(diamond, messages, 0, threads));
    }
    g_samples.reset(static_cast<std::size_t>(latency_messages));
    run_rgbdflow(reg, diamond, latency_messages, period_us, threads);
    ours.hop_p50_us = g_samples.quantile_us(0.5) / hops;
    ours.hop_p99_us = g_samples.quantile_us(0.99) / hops;
    g_samples.reset(static_cast<std::size_t>(latency_messages));
    run_tbb(diamond, latency_messages, period_us, threads);
    tbb.hop_p50_us = g_samples.quantile_us(0.5) / hops;
    tbb.hop_p99_us = g_samples.quantile_us(0.99) / hops;
    const char* name = diamond ? "diamond" : "chain8";
    std::printf("%-8s %-10s %14.0f %12.2f %12.2f\n", name, "rgbdflow", ours.rate, ours.hop_p50_us,
                ours.hop_p99_us);
    std::printf("%-8s %-10s %14.0f %12.2f %12.2f\n", name, "tbb", tbb.rate, tbb.hop_p50_us, tbb.hop_p99_us);
    std::printf("%-8s %-10s %13.2fx %11.2fx %11.2fx   (rgbdflow / tbb; throughput target >= 1.0x)\n", name,
                "ratio", ours.rate / tbb.rate, ours.hop_p50_us / tbb.hop_p50_us,
                ours.hop_p99_us / tbb.hop_p99_us);
  }
  return 0;
}
