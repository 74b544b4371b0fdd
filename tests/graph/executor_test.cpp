// Scheduler tests: chains, diamonds and joins under every queue policy, bounded
// queues behind a slow sink, parallel instances in order, failure and stop.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <future>

#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/summary.hpp"
#include "test_nodes.hpp"

namespace rgbdflow {
namespace {

using test::collected;

class GraphBuilder {
 public:
  GraphBuilder() { test::register_test_nodes(registry_); }
  GraphBuilder& node(const std::string& name, const std::string& type,
                     std::map<std::string, ParamValue> params = {}, int parallel = 1,
                     AlignBy align = AlignBy::kSeq, double tol_s = 0) {
    NodeDef d;
    d.name = name;
    d.type = type;
    d.parallel = parallel;
    d.align = align;
    d.align_tolerance_s = tol_s;
    std::map<std::string, ParamValue> values;
    for (const auto& p : registry_.find(type)->spec.params()) values[p.name] = *p.default_value;
    for (auto& [k, v] : params) values[k] = v;
    d.params = Params(values);
    g_.nodes.push_back(d);
    return *this;
  }
  GraphBuilder& edge(const std::string& from, const std::string& to, std::size_t queue = 4,
                     QueuePolicy policy = QueuePolicy::kBlock) {
    EdgeDef e;
    e.from_node = from.substr(0, from.find('.'));
    e.from_port = from.substr(from.find('.') + 1);
    e.to_node = to.substr(0, to.find('.'));
    e.to_port = to.substr(to.find('.') + 1);
    e.queue = queue;
    e.policy = policy;
    g_.edges.push_back(e);
    return *this;
  }
  RunResult run(int threads = 2, std::function<void(Executor&)> during = {}) {
    g_.name = "test";
    ExecutorOptions o;
    o.threads = threads;
    if (std::getenv("RGBDFLOW_TEST_DEBUG"))
      o.on_metrics = [](const MetricsSnapshot& m) {
        std::fprintf(stderr, "%s\n", rgbdflow::summary_table(m).c_str());
      };
    Executor ex(g_, registry_, o);
    if (!during) return ex.run();
    auto fut = std::async(std::launch::async, [&ex] { return ex.run(); });
    during(ex);
    return fut.get();
  }
  const Registry& registry() const { return registry_; }
  GraphDef& graph() { return g_; }

 private:
  Registry registry_;
  GraphDef g_;
};

/// Runs with a watchdog: a deadlock fails the test instead of hanging the suite.
RunResult run_with_timeout(GraphBuilder& b, int threads = 2,
                           std::chrono::seconds limit = std::chrono::seconds(30)) {
  auto fut = std::async(std::launch::async, [&b, threads] { return b.run(threads); });
  if (fut.wait_for(limit) != std::future_status::ready) {
    ADD_FAILURE() << "graph did not finish within " << limit.count() << " s (deadlock?)";
    std::abort();
  }
  return fut.get();
}

const EdgeMetrics& edge_metrics(const RunResult& r, const std::string& to) {
  for (const auto& e : r.metrics.edges)
    if (e.to == to) return e;
  throw std::runtime_error("no edge to " + to);
}

class PolicyTest : public ::testing::TestWithParam<QueuePolicy> {
 protected:
  void SetUp() override { collected().clear(); }
};

TEST_P(PolicyTest, ChainOfEightDeliversInOrderAndCountsDrops) {
  const QueuePolicy policy = GetParam();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{500}}});
  std::string prev = "src.out";
  for (int i = 0; i < 6; ++i) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "r%d", i);  // not "r" + to_string: GCC 12's false -Wrestrict
    const std::string name = buf;
    b.node(name, "relay");
    b.edge(prev, name + ".in", 4, policy);
    prev = name + ".out";
  }
  b.node("sink", "collect", {{"sleep_us", std::int64_t{policy == QueuePolicy::kBlock ? 0 : 50}}});
  b.edge(prev, "sink.in", 4, policy);
  const RunResult r = run_with_timeout(b);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
  const auto& seqs = collected().seqs["sink"];
  ASSERT_FALSE(seqs.empty());
  EXPECT_TRUE(std::is_sorted(seqs.begin(), seqs.end()));
  EXPECT_EQ(std::adjacent_find(seqs.begin(), seqs.end()), seqs.end()) << "duplicate delivery";
  std::uint64_t dropped = 0;
  for (const auto& e : r.metrics.edges) {
    dropped += e.dropped_full;
    EXPECT_LE(e.high_water, e.capacity) << e.from << " -> " << e.to;
  }
  EXPECT_EQ(seqs.size() + dropped, 500u);
  if (policy == QueuePolicy::kBlock) {
    EXPECT_EQ(seqs.size(), 500u);
  }
  EXPECT_EQ(seqs.back(), 499u) << "the last message must survive any policy";
  EXPECT_EQ(collected().flushes["sink"], 1);
}

TEST_P(PolicyTest, DiamondWithGatedBranchJoinsWithoutDeadlock) {
  const QueuePolicy policy = GetParam();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{400}}});
  b.node("fast", "relay");
  b.node("gate", "relay",
         {{"keep_every", std::int64_t{3}}, {"sleep_us", std::int64_t{20}}, {"jitter", true}});
  b.node("join", "join");
  b.node("sink", "collect");
  b.edge("src.out", "fast.in", 2, policy).edge("src.out", "gate.in", 2, policy);
  b.edge("fast.out", "join.a", 2, policy).edge("gate.out", "join.b", 2, policy);
  b.edge("join.out", "sink.in", 2, policy);
  const RunResult r = run_with_timeout(b);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;  // join throws on mismatched seqs
  const auto& seqs = collected().seqs["sink"];
  for (auto s : seqs) EXPECT_EQ(s % 3, 0u);
  const auto& values = collected().values["sink"];
  for (std::size_t i = 0; i < seqs.size(); ++i) EXPECT_EQ(values[i], 2 * static_cast<std::int64_t>(seqs[i]));
  if (policy == QueuePolicy::kBlock) {
    EXPECT_EQ(seqs.size(), 134u);  // 0, 3, ..., 399
    EXPECT_EQ(edge_metrics(r, "join.a").dropped_unmatched, 400u - 134u);
  }
}

INSTANTIATE_TEST_SUITE_P(AllPolicies, PolicyTest,
                         ::testing::Values(QueuePolicy::kBlock, QueuePolicy::kDropOldest,
                                           QueuePolicy::kLatest),
                         [](const auto& info) { return std::string(queue_policy_name(info.param)); });

TEST(Executor, SingleWorkerCannotDeadlockOnJoin) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{300}}});
  b.node("x", "relay").node("y", "relay", {{"keep_every", std::int64_t{10}}});
  b.node("join", "join").node("sink", "collect");
  b.edge("src.out", "x.in", 1)
      .edge("src.out", "y.in", 1)
      .edge("x.out", "join.a", 1)
      .edge("y.out", "join.b", 1);
  b.edge("join.out", "sink.in", 1);
  const RunResult r = run_with_timeout(b, 1);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
  EXPECT_EQ(collected().seqs["sink"].size(), 30u);
}

TEST(Executor, BranchesOfRealCostRunOnTwoWorkersAtOnce) {
  // Cheap steps stay on one worker; steps that take time must not. Each step of
  // `left` meets the step of `right` with the same seq, so both run at the same time
  // on the two workers, or the rendezvous times out and counts a miss.
  collected().clear();
  auto& st = test::Rendezvous::state();
  {
    std::lock_guard lk(st.mu);
    st.arrived.clear();
    st.met = st.missed = 0;
  }
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{40}}});
  b.node("left", "rendezvous").node("right", "rendezvous");
  b.node("join", "join").node("sink", "collect");
  b.edge("src.out", "left.in").edge("src.out", "right.in");
  b.edge("left.out", "join.a").edge("right.out", "join.b").edge("join.out", "sink.in");
  const RunResult r = run_with_timeout(b, 2);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
  EXPECT_EQ(collected().seqs["sink"].size(), 40u);
  std::lock_guard lk(st.mu);
  EXPECT_EQ(st.met, 80);
  EXPECT_EQ(st.missed, 0);
}

TEST(Executor, LossyEdgeToAFastConsumerDropsNothingWithOneWorker) {
  // Batching must not make a cheap producer outrun its consumer on a lossy edge:
  // with one worker, depth first, the sink takes every message before the next.
  for (QueuePolicy policy : {QueuePolicy::kDropOldest, QueuePolicy::kLatest}) {
    collected().clear();
    GraphBuilder b;
    b.node("src", "counter", {{"count", std::int64_t{3000}}}).node("sink", "collect");
    b.edge("src.out", "sink.in", 4, policy);
    const RunResult r = run_with_timeout(b, 1);
    ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
    EXPECT_EQ(collected().seqs["sink"].size(), 3000u) << queue_policy_name(policy);
    EXPECT_EQ(edge_metrics(r, "sink.in").dropped_full, 0u) << queue_policy_name(policy);
  }
}

TEST(Executor, AStepThatStallsDoesNotStallTheOtherWorker) {
  // The sink is cheap until it sleeps 100 ms once. The other worker must notice
  // (its peer overran its estimate) and run the source meanwhile: most of the
  // 64-slot queue behind the stall is produced during it. Whether the other worker
  // is asleep or looking when the stall begins is up to the threads, so the
  // scenario runs several times.
  for (int run = 0; run < 6; ++run) {
    collected().clear();
    GraphBuilder b;
    b.node("src", "counter", {{"count", std::int64_t{1000}}});
    b.node("sink", "collect", {{"stall_at", std::int64_t{500}}, {"stall_ms", 100}});
    b.edge("src.out", "sink.in", 64);
    const RunResult r = run_with_timeout(b, 2);
    ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
    const auto& seqs = collected().seqs["sink"];
    const auto& stamps = collected().stamps["sink"];
    ASSERT_EQ(seqs.size(), 1000u);
    const std::int64_t stall_end = collected().stall_end_ns["sink"];
    int during = 0;  // messages after the stalled one, produced before it ended
    for (std::size_t i = 0; i < seqs.size(); ++i)
      if (seqs[i] > 500 && stamps[i] < stall_end) ++during;
    EXPECT_GE(during, 32) << "run " << run;
  }
}

TEST(Executor, SlowSinkKeepsMemoryBounded) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{200}}}).node("r", "relay");
  b.node("sink", "collect", {{"sleep_us", std::int64_t{200}}});
  b.edge("src.out", "r.in", 3).edge("r.out", "sink.in", 3);
  const RunResult r = run_with_timeout(b);
  ASSERT_EQ(r.status, RunStatus::kOk);
  EXPECT_EQ(collected().seqs["sink"].size(), 200u);
  for (const auto& e : r.metrics.edges) EXPECT_LE(e.high_water, 3u) << e.to;
}

TEST(Executor, ParallelInstancesKeepSequenceOrder) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{200}}});
  b.node("work", "relay", {{"sleep_us", std::int64_t{300}}, {"jitter", true}}, 4);
  b.node("sink", "collect");
  b.edge("src.out", "work.in", 8).edge("work.out", "sink.in", 8);
  const RunResult r = run_with_timeout(b, 2);
  ASSERT_EQ(r.status, RunStatus::kOk);
  const auto& seqs = collected().seqs["sink"];
  ASSERT_EQ(seqs.size(), 200u);
  for (std::size_t i = 0; i < seqs.size(); ++i) ASSERT_EQ(seqs[i], i);
}

TEST(Executor, OptionalInputIsAbsentWhenItsProducerSkips) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{50}}});
  b.node("a", "relay").node("b", "relay").node("c", "relay", {{"keep_every", std::int64_t{5}}});
  b.node("join", "join").node("sink", "collect");
  b.edge("src.out", "a.in").edge("src.out", "b.in").edge("src.out", "c.in");
  b.edge("a.out", "join.a").edge("b.out", "join.b").edge("c.out", "join.c").edge("join.out", "sink.in");
  const RunResult r = run_with_timeout(b);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
  const auto& values = collected().values["sink"];
  ASSERT_EQ(values.size(), 50u);
  for (std::size_t i = 0; i < values.size(); ++i)
    EXPECT_EQ(values[i], static_cast<std::int64_t>(i % 5 == 0 ? 3 * i : 2 * i)) << i;
}

// A node that answers its inputs late (Emits::kLater): a seq join behind it waits for
// the late message instead of pairing its partner with nothing.
TEST(Executor, HeldOutputPairsEveryMessageWithOptionalPartner) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{60}}});
  b.node("late", "hold", {{"hold", std::int64_t{5}}}).node("join", "join").node("sink", "collect");
  b.edge("src.out", "join.a", 8).edge("src.out", "join.b", 8).edge("src.out", "late.in");
  b.edge("late.out", "join.c").edge("join.out", "sink.in");
  const RunResult r = run_with_timeout(b);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
  const auto& values = collected().values["sink"];
  ASSERT_EQ(values.size(), 60u);
  for (std::size_t i = 0; i < values.size(); ++i) EXPECT_EQ(values[i], static_cast<std::int64_t>(3 * i)) << i;
  EXPECT_EQ(edge_metrics(r, "join.c").dropped_unmatched, 0u);
  EXPECT_EQ(edge_metrics(r, "join.c").late, 0u);
}

TEST(Executor, HeldOutputPairsEveryMessageWithRequiredPartner) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{60}}});
  b.node("late", "hold", {{"hold", std::int64_t{5}}}).node("join", "join").node("sink", "collect");
  b.edge("src.out", "late.in").edge("late.out", "join.a").edge("src.out", "join.b", 8);
  b.edge("join.out", "sink.in");
  const RunResult r = run_with_timeout(b);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
  const auto& values = collected().values["sink"];
  ASSERT_EQ(values.size(), 60u);
  for (std::size_t i = 0; i < values.size(); ++i) EXPECT_EQ(values[i], static_cast<std::int64_t>(2 * i)) << i;
  EXPECT_EQ(edge_metrics(r, "join.b").dropped_unmatched, 0u);
}

// An input declared Joins::kAlone takes what a producer emits at its end of stream for
// seqs the node's join consumed long ago: each message a step of its own, all of them
// before the node's flush (a seq-joined optional input would drop them as unmatched).
TEST(Executor, AloneInputDeliversEndOfStreamMessagesBeforeTheFlush) {
  for (const int threads : {1, 2}) {
    collected().clear();
    GraphBuilder b;
    b.node("src", "counter", {{"count", std::int64_t{60}}});
    b.node("late", "hold", {{"hold", std::int64_t{1000}}}).node("tally", "tally");
    b.edge("src.out", "tally.in", 8).edge("src.out", "late.in").edge("late.out", "tally.late", 4);
    b.edge("src.out", "tally.other", 8);
    const RunResult r = run_with_timeout(b, threads);
    ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
    ASSERT_EQ(collected().flushes["tally"], 1);
    EXPECT_EQ(collected().values["tally.in"], std::vector<std::int64_t>{60});
    const auto& late = collected().seqs["tally.late"];
    ASSERT_EQ(late.size(), 60u) << threads << " threads";
    for (std::size_t i = 0; i < late.size(); ++i) EXPECT_EQ(late[i], i);
    EXPECT_EQ(edge_metrics(r, "tally.late").dropped_unmatched, 0u);
    EXPECT_EQ(edge_metrics(r, "tally.other").dropped_unmatched, 0u);
  }
}

// A held port that skips a message releases it at once: the join goes on without the
// partner and never waits for its queue to fill.
TEST(Executor, HeldOutputThatSkipsReleasesPartnersAtOnce) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{60}}});
  b.node("late", "hold", {{"hold", std::int64_t{0}}, {"skip_every", std::int64_t{3}}});
  b.node("join", "join").node("sink", "collect");
  b.edge("src.out", "join.a").edge("src.out", "join.b").edge("src.out", "late.in");
  b.edge("late.out", "join.c").edge("join.out", "sink.in");
  const RunResult r = run_with_timeout(b, 1);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
  const auto& values = collected().values["sink"];
  ASSERT_EQ(values.size(), 60u);
  for (std::size_t i = 0; i < values.size(); ++i)
    EXPECT_EQ(values[i], static_cast<std::int64_t>(i % 3 == 0 ? 2 * i : 3 * i)) << i;
  EXPECT_EQ(edge_metrics(r, "join.c").late, 0u);  // released, never waited for
}

// Context::input_complete_upto: a node aligned with `any` sees how far a gated input is
// complete, never beyond what has arrived, never going back, and at the end past the
// last kept seq (the gate's skipped seqs move the producer's bound).
TEST(Executor, InputCompleteUptoFollowsAGatedProducer) {
  for (const int threads : {1, 2}) {
    collected().clear();
    GraphBuilder b;
    b.node("src", "counter", {{"count", std::int64_t{60}}});
    b.node("gate", "relay", {{"keep_every", std::int64_t{7}}, {"sleep_us", std::int64_t{200}}});
    b.node("watch", "progress", {{"keep_every", std::int64_t{7}}, {"count", std::int64_t{60}}}, 1,
           AlignBy::kAny);
    b.edge("src.out", "gate.in").edge("gate.out", "watch.in").edge("src.out", "watch.tick", 64);
    const RunResult r = run_with_timeout(b, threads);
    ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
    const auto& upto = collected().values["watch"];
    ASSERT_FALSE(upto.empty());
    for (std::size_t i = 1; i < upto.size(); ++i) EXPECT_GE(upto[i], upto[i - 1]) << i;
    EXPECT_GE(upto.back(), 56) << threads << " threads";   // the last kept seq
    EXPECT_LT(upto.front(), 59) << threads << " threads";  // the ticks run ahead of the slow gate
  }
}

// A partner that lags more than the consumer's queue holds: the full queue bounds the
// wait; the steps that went without it are counted, the late messages dropped as
// unmatched, and nothing stalls.
TEST(Executor, OptionalPartnerLaggingMoreThanTheQueueIsCountedLate) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{60}}});
  b.node("late", "hold", {{"hold", std::int64_t{9}}}).node("join", "join").node("sink", "collect");
  b.edge("src.out", "join.a", 4).edge("src.out", "join.b", 4).edge("src.out", "late.in", 16);
  b.edge("late.out", "join.c", 16).edge("join.out", "sink.in");
  const RunResult r = run_with_timeout(b);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
  const auto& values = collected().values["sink"];
  ASSERT_EQ(values.size(), 60u);
  std::uint64_t without = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    ASSERT_TRUE(values[i] == static_cast<std::int64_t>(2 * i) ||
                values[i] == static_cast<std::int64_t>(3 * i));
    without += values[i] == static_cast<std::int64_t>(2 * i) && i > 0 ? 1 : 0;
  }
  const EdgeMetrics& c = edge_metrics(r, "join.c");
  EXPECT_GT(c.late, 0u);
  EXPECT_GE(c.late, without);  // seq 0 sums to 0 either way
  EXPECT_LE(c.late, without + 1);
  EXPECT_EQ(c.delivered, 60u);
  EXPECT_EQ(c.dropped_unmatched, c.late);  // every late message came, and found its step gone
}

// A required partner that lags more than the queues hold can never be paired: the run
// fails with a message naming the full queue, and sinks still flush.
TEST(Executor, JoinThatCanNeverCompleteIsReportedAsAStall) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{60}}});
  b.node("late", "hold", {{"hold", std::int64_t{20}}}).node("join", "join").node("sink", "collect");
  b.edge("src.out", "late.in", 4).edge("late.out", "join.a").edge("src.out", "join.b", 4);
  b.edge("join.out", "sink.in");
  const RunResult r = run_with_timeout(b);
  ASSERT_EQ(r.status, RunStatus::kFailed);
  EXPECT_NE(r.error.find("graph stalled"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("'src.out -> join.b': full (4/4)"), std::string::npos) << r.error;
  EXPECT_EQ(collected().flushes["sink"], 1);
}

// A step that emits more messages than its consumer's queue holds: the queue never
// goes above its capacity, the rest waits as the producer's backlog, nothing is lost.
TEST(Executor, BurstNeverFillsAQueueAboveItsCapacity) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{100}}});
  b.node("burst", "hold", {{"hold", std::int64_t{24}}})
      .node("sink", "collect", {{"sleep_us", std::int64_t{200}}});
  b.edge("src.out", "burst.in").edge("burst.out", "sink.in", 4);
  const RunResult r = run_with_timeout(b);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
  const auto& seqs = collected().seqs["sink"];
  ASSERT_EQ(seqs.size(), 100u);
  for (std::size_t i = 0; i < seqs.size(); ++i) EXPECT_EQ(seqs[i], i);
  for (const auto& e : r.metrics.edges) EXPECT_LE(e.high_water, e.capacity) << e.from << " -> " << e.to;
  EXPECT_EQ(edge_metrics(r, "sink.in").high_water, 4u);
  EXPECT_GE(edge_metrics(r, "sink.in").backlog_high_water, 21u);  // 25 emitted at once
}

TEST(Executor, StampAlignmentPairsNearestWithinTolerance) {
  collected().clear();
  GraphBuilder b;
  // a: 0, 33, 66 ms ...; b: 10, 20, 30 ... ms. Nearest b within 4 ms of each a.
  b.node("a", "counter", {{"count", std::int64_t{30}}, {"stamp_step_ms", 33.0}});
  b.node("b", "counter", {{"count", std::int64_t{100}}, {"stamp_step_ms", 10.0}, {"stamp_offset_ms", 10.0}});
  b.node("join", "join", {{"check_seq", false}}, 1, AlignBy::kStamp, 0.004).node("sink", "collect");
  b.edge("a.out", "join.a").edge("b.out", "join.b").edge("join.out", "sink.in");
  const RunResult r = run_with_timeout(b);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
  std::vector<std::int64_t> expected;
  for (int i = 0; i < 30; ++i) {
    const double ta = 33.0 * i;
    const int j = static_cast<int>(std::lround((ta - 10.0) / 10.0));
    if (j >= 0 && j < 100 && std::abs(10.0 + 10.0 * j - ta) <= 4.0) expected.push_back(i + j);
  }
  EXPECT_EQ(collected().values["sink"], expected);
}

TEST(Executor, FailingNodeStopsGraphNamesNodeAndSeqAndSinksFlush) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{-1}}});
  b.node("boom", "relay", {{"throw_at", std::int64_t{17}}}).node("sink", "collect");
  b.edge("src.out", "boom.in").edge("boom.out", "sink.in");
  const RunResult r = run_with_timeout(b);
  EXPECT_EQ(r.status, RunStatus::kFailed);
  EXPECT_NE(r.error.find("node 'boom'"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("type relay"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("seq 17"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("injected failure"), std::string::npos) << r.error;
  EXPECT_EQ(collected().flushes["sink"], 1);
  const auto& seqs = collected().seqs["sink"];
  ASSERT_EQ(seqs.size(), 17u) << "everything computed before the failure reaches the sink";
}

TEST(Executor, StopRequestDrainsAndFlushes) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{-1}}, {"period_us", std::int64_t{100}}});
  b.node("r", "relay").node("sink", "collect");
  b.edge("src.out", "r.in").edge("r.out", "sink.in");
  const RunResult r = b.run(2, [](Executor& ex) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ex.request_stop();
  });
  EXPECT_EQ(r.status, RunStatus::kInterrupted);
  EXPECT_EQ(collected().flushes["sink"], 1);
  const auto& seqs = collected().seqs["sink"];
  ASSERT_GT(seqs.size(), 10u);
  // Lossless edges: everything the source emitted reached the sink.
  EXPECT_EQ(seqs.size(), seqs.back() + 1);
}

TEST(Executor, SigintStopsGracefully) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{-1}}, {"period_us", std::int64_t{100}}})
      .node("sink", "collect");
  b.edge("src.out", "sink.in");
  b.graph().name = "sig";
  ExecutorOptions o;
  o.threads = 2;
  Executor ex(b.graph(), b.registry(), o);
  SignalGuard guard(ex);
  std::thread killer([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::raise(SIGINT);
  });
  const RunResult r = ex.run();
  killer.join();
  EXPECT_EQ(r.status, RunStatus::kInterrupted);
  EXPECT_EQ(collected().flushes["sink"], 1);
  EXPECT_GT(collected().seqs["sink"].size(), 10u);
}

TEST(Executor, MetricsCountEverything) {
  collected().clear();
  GraphBuilder b;
  b.node("src", "counter", {{"count", std::int64_t{100}}}).node("r", "relay").node("sink", "collect");
  b.edge("src.out", "r.in").edge("r.out", "sink.in");
  const RunResult r = run_with_timeout(b);
  ASSERT_EQ(r.status, RunStatus::kOk);
  ASSERT_EQ(r.metrics.nodes.size(), 3u);
  EXPECT_EQ(r.metrics.nodes[1].messages_in, 100u);
  EXPECT_EQ(r.metrics.nodes[1].messages_out, 100u);
  EXPECT_EQ(r.metrics.source_total, 100);
  EXPECT_EQ(edge_metrics(r, "sink.in").delivered, 100u);
  EXPECT_NE(rgbdflow::summary_table(r.metrics).find("sink"), std::string::npos);
  for (const auto& n : r.metrics.nodes) EXPECT_EQ(n.state, NodeState::kFinished) << n.name;
}

TEST(Executor, RunsAWholeGraphFromInlineYaml) {
  collected().clear();
  Registry registry;
  test::register_test_nodes(registry);
  const GraphDef g = load_graph_string(R"(
graph: inline
nodes:
  src: { type: counter, params: { count: 60 } }
  even: { type: relay, params: { keep_every: 2 }, inputs: { in: src.out } }
  all: { type: relay, parallel: 2, inputs: { in: src.out } }
  join: { type: join, inputs: { a: all.out, b: { from: even.out, queue: 2, policy: block } } }
  sink: { type: collect, inputs: { in: join.out } }
)",
                                       registry);
  ExecutorOptions o;
  o.threads = 2;
  Executor ex(g, registry, o);
  const RunResult r = ex.run();
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
  const auto& values = collected().values["sink"];
  ASSERT_EQ(values.size(), 30u);
  for (std::size_t i = 0; i < values.size(); ++i) EXPECT_EQ(values[i], static_cast<std::int64_t>(4 * i));
}

}  // namespace
}  // namespace rgbdflow
