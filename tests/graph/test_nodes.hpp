// Small node types for runtime tests, registered in-process (test_nodes.cpp) and,
// for the harness/loader tests, built as real plugins (plugins/).
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "rgbdflow/graph/node.hpp"
#include "rgbdflow/graph/registry.hpp"

namespace rgbdflow::test {

/// Everything the test sinks saw, by sink name. Test-only global state.
struct Collected {
  std::mutex mu;
  std::map<std::string, std::vector<std::uint64_t>> seqs;
  std::map<std::string, std::vector<std::int64_t>> values;
  std::map<std::string, std::vector<std::int64_t>> stamps;  // header stamps [ns]
  std::map<std::string, std::int64_t> stall_end_ns;         // wall clock after a stall
  std::map<std::string, int> flushes;
  void clear() {
    std::lock_guard lk(mu);
    seqs.clear();
    values.clear();
    stamps.clear();
    stall_end_ns.clear();
    flushes.clear();
  }
};
Collected& collected();

/// Emits `count` integers (value = seq); count < 0 runs until stopped.
class CounterSource : public Node {
 public:
  static constexpr Output<std::int64_t> kOut{"out", "the counter"};
  static void describe(NodeSpec& s) {
    s.doc("Emits 0, 1, 2, ...").traits(kSource).output(kOut);
    s.param("count", 100, "messages to emit; -1 = until stopped").min(-1);
    s.param("period_us", 0, "pause between messages").range(0, 1e6).unit("us");
    s.param("stamp_step_ms", 0.0, "timestamp step; 0 = wall clock").unit("ms");
    s.param("stamp_offset_ms", 0.0, "timestamp offset").unit("ms");
  }
  explicit CounterSource(const NodeConfig& c)
      : count_(c.params.get<std::int64_t>("count")),
        period_us_(c.params.get<int>("period_us")),
        step_ms_(c.params.get<double>("stamp_step_ms")),
        offset_ms_(c.params.get<double>("stamp_offset_ms")) {}
  void process(Context& ctx) override {
    if ((count_ >= 0 && static_cast<std::int64_t>(ctx.header().seq) >= count_) || ctx.stop_requested()) {
      ctx.finish();
      return;
    }
    if (count_ >= 0) ctx.set_total(count_);
    if (period_us_ > 0) std::this_thread::sleep_for(std::chrono::microseconds(period_us_));
    Header h = ctx.header();
    if (step_ms_ > 0) h.stamp_ns = static_cast<std::int64_t>((offset_ms_ + step_ms_ * h.seq) * 1e6);
    ctx.emit(kOut, static_cast<std::int64_t>(h.seq), h);
  }

 private:
  std::int64_t count_;
  int period_us_;
  double step_ms_, offset_ms_;
};

/// Passes integers through, optionally sleeping, dropping some, or throwing.
class Relay : public Node {
 public:
  static constexpr Input<std::int64_t> kIn{"in", "input"};
  static constexpr Output<std::int64_t> kOut{"out", "output"};
  static void describe(NodeSpec& s) {
    s.doc("Relays integers.").traits(kStateless).input(kIn).output(kOut);
    s.param("sleep_us", 0, "work per message").range(0, 1e6).unit("us");
    s.param("jitter", false, "sleep a pseudo-random 0..sleep_us instead");
    s.param("keep_every", 1, "emit only seqs divisible by this (gating)").min(1);
    s.param("throw_at", -1, "throw at this seq; -1 = never").min(-1);
  }
  explicit Relay(const NodeConfig& c)
      : sleep_us_(c.params.get<int>("sleep_us")),
        jitter_(c.params.get<bool>("jitter")),
        keep_every_(c.params.get<int>("keep_every")),
        throw_at_(c.params.get<std::int64_t>("throw_at")) {}
  void process(Context& ctx) override {
    const auto seq = ctx.header().seq;
    if (static_cast<std::int64_t>(seq) == throw_at_) throw DataError("injected failure");
    if (sleep_us_ > 0) {
      const int us =
          jitter_ ? static_cast<int>((seq * 2654435761u) % static_cast<unsigned>(sleep_us_ + 1)) : sleep_us_;
      std::this_thread::sleep_for(std::chrono::microseconds(us));
    }
    if (seq % static_cast<std::uint64_t>(keep_every_) != 0) return;
    ctx.emit(kOut, *ctx.get(kIn));
  }

 private:
  int sleep_us_;
  bool jitter_;
  int keep_every_;
  std::int64_t throw_at_;
};

/// Sums two aligned inputs; records a mismatch of sequence numbers as an error.
class Join : public Node {
 public:
  static constexpr Input<std::int64_t> kA{"a", "first"};
  static constexpr Input<std::int64_t> kB{"b", "second"};
  static constexpr Input<std::int64_t> kC{"c", "optional third", true};
  static constexpr Output<std::int64_t> kOut{"out", "a + b (+ c)"};
  static void describe(NodeSpec& s) {
    s.doc("Joins two streams.").input(kA).input(kB).input(kC).output(kOut);
    s.param("check_seq", true, "fail when a and b carry different sequence numbers");
  }
  explicit Join(const NodeConfig& c) : check_seq_(c.params.get<bool>("check_seq")) {}
  void process(Context& ctx) override {
    if (check_seq_ && ctx.header_of(kA).seq != ctx.header_of(kB).seq && ctx.has(kA) && ctx.has(kB))
      throw std::logic_error("join got mismatched sequence numbers");
    std::int64_t sum = (ctx.has(kA) ? *ctx.get(kA) : 0) + (ctx.has(kB) ? *ctx.get(kB) : 0);
    if (ctx.has(kC)) sum += *ctx.get(kC);
    ctx.emit(kOut, sum);
  }

 private:
  bool check_seq_;
};

/// Records what arrives (seq and value) under its node name; flush counted.
class Collect : public Node {
 public:
  static constexpr Input<std::int64_t> kIn{"in", "input"};
  static void describe(NodeSpec& s) {
    s.doc("Collects integers.").traits(kSink).input(kIn);
    s.param("sleep_us", 0, "work per message").range(0, 1e6).unit("us");
    s.param("stall_at", -1, "sleep stall_ms once at this seq; -1 = never").min(-1);
    s.param("stall_ms", 0, "length of the stall").range(0, 10000).unit("ms");
  }
  explicit Collect(const NodeConfig& c)
      : name_(c.name),
        sleep_us_(c.params.get<int>("sleep_us")),
        stall_at_(c.params.get<std::int64_t>("stall_at")),
        stall_ms_(c.params.get<int>("stall_ms")) {}
  void process(Context& ctx) override {
    if (sleep_us_ > 0) std::this_thread::sleep_for(std::chrono::microseconds(sleep_us_));
    std::int64_t stall_end = -1;
    if (static_cast<std::int64_t>(ctx.header().seq) == stall_at_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(stall_ms_));
      stall_end = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
    }
    std::lock_guard lk(collected().mu);
    if (stall_end >= 0) collected().stall_end_ns[name_] = stall_end;
    collected().stamps[name_].push_back(ctx.header().stamp_ns);
    collected().seqs[name_].push_back(ctx.header().seq);
    collected().values[name_].push_back(*ctx.get(kIn));
  }
  void flush(Context&) override {
    std::lock_guard lk(collected().mu);
    ++collected().flushes[name_];
  }

 private:
  std::string name_;
  int sleep_us_;
  std::int64_t stall_at_;
  int stall_ms_;
};

/// Meets its peers: each step waits (up to `timeout_ms`) until `parties` steps of
/// rendezvous nodes with the same sequence number are running at the same time,
/// and counts whether they met. Proves that work runs on several workers at once.
class Rendezvous : public Node {
 public:
  static constexpr Input<std::int64_t> kIn{"in", "input"};
  static constexpr Output<std::int64_t> kOut{"out", "the input"};
  static void describe(NodeSpec& s) {
    s.doc("Waits for its peers.").input(kIn).output(kOut);
    s.param("parties", 2, "steps that must run together").min(1);
    s.param("timeout_ms", 5000, "give up waiting after this").min(1).unit("ms");
  }
  explicit Rendezvous(const NodeConfig& c)
      : parties_(c.params.get<int>("parties")), timeout_ms_(c.params.get<int>("timeout_ms")) {}
  void process(Context& ctx) override {
    State& st = state();
    std::unique_lock lk(st.mu);
    const auto seq = ctx.header().seq;
    ++st.arrived[seq];
    st.cv.notify_all();
    const bool met = st.cv.wait_for(lk, std::chrono::milliseconds(timeout_ms_),
                                    [&] { return st.arrived[seq] >= parties_; });
    ++(met ? st.met : st.missed);
    lk.unlock();
    ctx.emit(kOut, *ctx.get(kIn));
  }
  struct State {
    std::mutex mu;
    std::condition_variable cv;
    std::map<std::uint64_t, int> arrived;
    int met = 0;
    int missed = 0;
  };
  static State& state() {
    static State s;
    return s;
  }

 private:
  int parties_;
  int timeout_ms_;
};

/// Buffers its inputs and answers them later (Emits::kLater): once `hold` inputs are
/// buffered it emits them all in one step (a burst); at end of stream the rest. Seqs
/// divisible by `skip_every` (> 0) are skipped: released at once, never emitted.
class Hold : public Node {
 public:
  static constexpr Input<std::int64_t> kIn{"in", "input"};
  static constexpr Output<std::int64_t> kOut{"out", "the inputs, late", Emits::kLater};
  static void describe(NodeSpec& s) {
    s.doc("Answers its inputs late.").input(kIn).output(kOut);
    s.param("hold", 5, "inputs buffered before they are emitted together").min(0);
    s.param("skip_every", 0, "skip seqs divisible by this (released, not emitted); 0 = none").min(0);
  }
  explicit Hold(const NodeConfig& c)
      : hold_(static_cast<std::size_t>(c.params.get<int>("hold"))),
        skip_every_(c.params.get<int>("skip_every")) {}
  void process(Context& ctx) override {
    const Header& h = ctx.header_of(kIn);
    if (skip_every_ > 0 && h.seq % static_cast<std::uint64_t>(skip_every_) == 0) {
      if (buffered_.empty()) ctx.release(kOut, h);  // nothing earlier is still owed
      return;
    }
    buffered_.emplace_back(h, *ctx.get(kIn));
    if (buffered_.size() > hold_) emit_all(ctx);
  }
  void flush(Context& ctx) override { emit_all(ctx); }

 private:
  void emit_all(Context& ctx) {
    for (auto& [h, v] : buffered_) ctx.emit(kOut, v, h);
    buffered_.clear();
  }
  std::size_t hold_;
  int skip_every_;
  std::vector<std::pair<Header, std::int64_t>> buffered_;
};

/// Counts aligned `in` messages and the messages of an input that joins nothing
/// (Joins::kAlone, e.g. what a producer emits at its end of stream); at flush records
/// both counts under "<name>.in" / "<name>.late" (the late seqs under "<name>.late").
class Tally : public Node {
 public:
  static constexpr Input<std::int64_t> kIn{"in", "aligned input"};
  static constexpr Input<std::int64_t> kOther{"other", "aligned optional input", true};
  static constexpr Input<std::int64_t> kLate{"late", "steps of its own", true, Joins::kAlone};
  static void describe(NodeSpec& s) { s.doc("Tallies.").traits(kSink).input(kIn).input(kOther).input(kLate); }
  explicit Tally(const NodeConfig& c) : name_(c.name) {}
  void process(Context& ctx) override {
    if (ctx.has(kLate) && (ctx.has(kIn) || ctx.has(kOther))) throw std::logic_error("alone input joined");
    if (ctx.has(kIn)) ++in_;
    if (ctx.has(kLate)) late_.push_back(ctx.header_of(kLate).seq);
  }
  void flush(Context&) override {
    std::lock_guard lk(collected().mu);
    collected().values[name_ + ".in"].push_back(in_);
    collected().seqs[name_ + ".late"] = late_;
    ++collected().flushes[name_];
  }

 private:
  std::string name_;
  std::int64_t in_ = 0;
  std::vector<std::uint64_t> late_;
};

/// With `align: any`: at every step, how far its input `in` (a gated relay keeping seqs
/// divisible by `keep_every`, of a source counting `count` seqs) is complete
/// (Context::input_complete_upto). Throws when the value claims a seq of `in` that has
/// not arrived; records the values under its name.
class Progress : public Node {
 public:
  static constexpr Input<std::int64_t> kTick{"tick", "every seq"};
  static constexpr Input<std::int64_t> kIn{"in", "the gated stream", true};
  static void describe(NodeSpec& s) {
    s.doc("Watches how far an input is complete.").traits(kSink).input(kTick).input(kIn);
    s.param("keep_every", 1, "the gate of `in`: seqs divisible by this").min(1);
    s.param("count", 1, "how many seqs the source behind the gate counts").min(1);
  }
  explicit Progress(const NodeConfig& c)
      : name_(c.name),
        keep_every_(static_cast<std::uint64_t>(c.params.get<int>("keep_every"))),
        last_(c.params.get<int>("count") - 1) {}
  void process(Context& ctx) override {
    if (ctx.has(kIn)) seen_.push_back(ctx.header_of(kIn).seq);
    const std::int64_t upto = ctx.input_complete_upto(kIn);
    // Every kept seq at or below `upto` must have arrived, in order (once the input has
    // ended, `upto` is past every seq: all of them).
    const std::int64_t bound = std::min(upto, last_);
    const std::int64_t kept = bound < 0 ? 0 : bound / static_cast<std::int64_t>(keep_every_) + 1;
    if (static_cast<std::int64_t>(seen_.size()) < kept)
      throw std::logic_error("input_complete_upto " + std::to_string(upto) + " but only " +
                             std::to_string(seen_.size()) + " messages of `in` arrived");
    std::lock_guard lk(collected().mu);
    collected().values[name_].push_back(upto);
  }

 private:
  std::string name_;
  std::uint64_t keep_every_;
  std::int64_t last_;
  std::vector<std::uint64_t> seen_;
};

inline void register_test_nodes(Registry& r) {
  r.add_node<Progress>("progress");
  r.add_node<Tally>("tally");
  r.add_node<Hold>("hold");
  r.add_node<Rendezvous>("rendezvous");
  r.add_node<CounterSource>("counter");
  r.add_node<Relay>("relay");
  r.add_node<Join>("join");
  r.add_node<Collect>("collect");
}

}  // namespace rgbdflow::test
