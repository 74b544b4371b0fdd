// Real node plugins for the CLI test: a counting source, a sink that writes the sum
// of what it received, and a node that fails at a given sequence number. Built once
// per type (RGBDFLOW_CLI_NODE selects which) because the loader finds a type by its
// file name.
#include <chrono>
#include <fstream>
#include <thread>

#include "rgbdflow/graph/registry.hpp"

namespace {

class Count : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Output<std::int64_t> kOut{"out", "0, 1, 2, ..."};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Emits the integers 0 .. n-1.").traits(rgbdflow::kSource);
    s.output(kOut);
    s.param("n", 10, "how many").range(0, 1000000);
    s.param("period_ms", 0.0, "pause before each value (tests of Ctrl-C only)").min(0).unit("ms");
    s.param("started_file", "", "created on the first step, so a test knows the graph runs");
    s.param("warn_every", 0, "warn on every k-th value (0: never; tests of the progress line)").min(0);
  }
  explicit Count(const rgbdflow::NodeConfig& c)
      : n_(c.params.get<std::int64_t>("n")),
        period_ms_(c.params.get<double>("period_ms")),
        started_file_(c.params.get<std::string>("started_file")),
        warn_every_(c.params.get<std::int64_t>("warn_every")) {}
  void process(rgbdflow::Context& ctx) override {
    ctx.set_total(n_);
    if (i_ == 0 && !started_file_.empty()) std::ofstream(started_file_) << "started\n";
    if (i_ >= n_ || ctx.stop_requested()) {
      ctx.finish();
      return;
    }
    if (period_ms_ > 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(period_ms_));
    if (warn_every_ > 0 && i_ > 0 && i_ % warn_every_ == 0) ctx.warn("value " + std::to_string(i_));
    ctx.emit(kOut, i_++);
  }

 private:
  std::int64_t n_;
  double period_ms_;
  std::string started_file_;
  std::int64_t warn_every_;
  std::int64_t i_ = 0;
};

class SumFile : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<std::int64_t> kIn{"in", "values to add"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Writes the sum of its inputs to a file at the end.").traits(rgbdflow::kSink);
    s.input(kIn);
    s.param("path", "sum.txt", "output file, relative to --out");
    s.param("flush_ms", 0.0, "pause in flush() before writing (tests of a second Ctrl-C only)")
        .min(0)
        .unit("ms");
  }
  explicit SumFile(const rgbdflow::NodeConfig& c)
      : path_(c.output_path(c.params.get<std::string>("path"))),
        flush_ms_(c.params.get<double>("flush_ms")) {}
  void process(rgbdflow::Context& ctx) override { sum_ += *ctx.get(kIn); }
  void flush(rgbdflow::Context&) override {
    if (flush_ms_ > 0) {
      std::ofstream(path_ + ".flushing") << "flushing\n";  // so a test knows the stop has begun
      std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(flush_ms_));
    }
    std::ofstream(path_) << sum_ << '\n';
  }

 private:
  std::string path_;
  double flush_ms_;
  std::int64_t sum_ = 0;
};

class FailAt : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<std::int64_t> kIn{"in", "values"};
  static constexpr rgbdflow::Output<std::int64_t> kOut{"out", "same values"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Passes values through; throws on the value `at`.");
    s.input(kIn).output(kOut);
    s.param("at", 3, "value that fails");
  }
  explicit FailAt(const rgbdflow::NodeConfig& c) : at_(c.params.get<std::int64_t>("at")) {}
  void process(rgbdflow::Context& ctx) override {
    const std::int64_t v = *ctx.get(kIn);
    if (v == at_) throw rgbdflow::DataError("bad value " + std::to_string(v));
    ctx.emit(kOut, v);
  }

 private:
  std::int64_t at_;
};

}  // namespace

#if RGBDFLOW_CLI_NODE == 1
RGBDFLOW_NODE(Count, "test_count")
#elif RGBDFLOW_CLI_NODE == 2
RGBDFLOW_NODE(SumFile, "test_sum_file")
#else
RGBDFLOW_NODE(FailAt, "test_fail_at")
#endif
