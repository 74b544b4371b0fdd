// The `rgbdflow` binary end to end: exit codes, diagnostics with file:line:col,
// `run` through real plugins, Ctrl-C.
#include <gtest/gtest.h>
#include <pty.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "rgbdflow/graph/metrics.hpp"
#include "rgbdflow/summary.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// Runs `rgbdflow <args>` with `plugin_path` (default: the test plugins) as search path.
Result rgbdflow(const std::string& args, const std::string& plugin_path = RGBDFLOW_TEST_PLUGIN_DIR) {
  const std::string cmd =
      "RGBDFLOW_PLUGIN_PATH='" + plugin_path + "' '" + std::string(RGBDFLOW_CLI) + "' " + args + " 2>&1";
  Result r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rgbdflow_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  fs::path dir_;
};

const char* kSumGraph = R"(graph: sum
nodes:
  count:
    type: test_count
    params: { n: 10 }
  twice:
    type: test_scale_int_missing_on_purpose
)";

const char* kValidGraph = R"(graph: sum
nodes:
  count:
    type: test_count
    params: { n: 10 }
  sum:
    type: test_sum_file
    inputs: { in: count.out }
)";

TEST_F(CliTest, ValidateBrokenFilePrintsLineAndExits2) {
  const std::string path = write("broken.yaml", kSumGraph);
  const Result r = rgbdflow("validate '" + path + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(
                path + ":7:11: error: node 'twice': unknown node type 'test_scale_int_missing_on_purpose'"),
            std::string::npos)
      << r.output;
}

TEST_F(CliTest, ValidatePrintsEveryError) {
  const std::string path = write("two.yaml", R"(graph: g
nodes:
  count:
    type: test_count
    params: { n: -1 }
  sum:
    type: test_sum_file
    inputs: { in: count.ou }
)");
  const Result r = rgbdflow("validate '" + path + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(path + ":5:18: error: node 'count' parameter 'n' is -1"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(path +
                          ":8:25: error: node 'sum' input 'in': node 'count' (type test_count) has no output "
                          "'ou' (did you mean 'out'?)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("2 errors"), std::string::npos) << r.output;
}

TEST_F(CliTest, ValidateOkAndOverrides) {
  const std::string path = write("ok.yaml", kValidGraph);
  Result r = rgbdflow("validate '" + path + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ok: graph 'sum', 2 nodes, 1 edges"), std::string::npos) << r.output;
  r = rgbdflow("validate '" + path + "' --set count.n=5 --set sum.path=x.txt");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = rgbdflow("validate --set count.n=abc '" + path + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--set count.n=abc: error: node 'count' parameter 'n': expected"),
            std::string::npos)
      << r.output;
}

TEST_F(CliTest, MissingFileIsAnInvalidGraph) {
  const Result r = rgbdflow("validate '" + (dir_ / "nope.yaml").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("nope.yaml: error: cannot open graph file"), std::string::npos) << r.output;
}

TEST_F(CliTest, UsageErrorsExit1AndHelpExits0) {
  EXPECT_EQ(rgbdflow("").exit_code, 1);
  EXPECT_EQ(rgbdflow("frobnicate").exit_code, 1);
  EXPECT_EQ(rgbdflow("validate").exit_code, 1);
  EXPECT_EQ(rgbdflow("run --threads -3 x.yaml").exit_code, 1);
  Result r = rgbdflow("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("Exit codes:"), std::string::npos) << r.output;
  for (const char* sub : {"run", "validate", "nodes", "inspect", "dot"}) {
    r = rgbdflow(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.output.find("4  interrupted"), std::string::npos) << sub << ":\n" << r.output;
  }
}

TEST_F(CliTest, RunWritesOutputsAndPrintsTable) {
  const std::string path = write("run.yaml", kValidGraph);
  const fs::path out = dir_ / "out";
  const Result r = rgbdflow("run '" + path + "' --set count.n=100 --out '" + out.string() + "' --threads 2");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::ifstream sum(out / "sum.txt");
  std::int64_t value = -1;
  sum >> value;
  EXPECT_EQ(value, 4950);                                            // 0 + 1 + ... + 99
  EXPECT_NE(r.output.find("count"), std::string::npos) << r.output;  // the metrics table names the nodes
}

// Runs `rgbdflow <args>` with stdout and stderr on a pseudo-terminal (the progress
// line only shows on a terminal); returns everything written to it.
Result rgbdflow_on_tty(const std::vector<std::string>& args) {
  Result r;
  int master = -1;
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  if (pid < 0) return r;
  if (pid == 0) {
    ::setenv("RGBDFLOW_PLUGIN_PATH", RGBDFLOW_TEST_PLUGIN_DIR, 1);
    std::vector<char*> argv{const_cast<char*>(RGBDFLOW_CLI)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(RGBDFLOW_CLI, argv.data());
    ::_exit(127);
  }
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n <= 0) break;  // EIO once the child closed the terminal
    r.output.append(buf, static_cast<std::size_t>(n));
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(master);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// On a terminal a warning never lands behind the progress line: the line is cleared
// first ("\r\033[K"), the warning gets a line of its own, and the progress line
// (frames/s of the source, named) is drawn again after it.
TEST_F(CliTest, WarningsClearAndRedrawTheProgressLine) {
  const std::string path = write("warn.yaml", kValidGraph);
  const fs::path out = dir_ / "out";
  const Result r = rgbdflow_on_tty({"run", path, "--set", "count.n=30", "--set", "count.period_ms=100",
                                    "--set", "count.warn_every=12", "--out", out.string(), "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("count "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" frames/s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" frames/s, lag "), std::string::npos)
      << "the source lag is on the line: " << r.output;
  EXPECT_EQ(r.output.find("msg/s"), std::string::npos) << r.output;
  int warnings = 0, redrawn = 0;
  for (std::size_t at = r.output.find("warning: node 'count'"); at != std::string::npos;
       at = r.output.find("warning: node 'count'", at + 1)) {
    ++warnings;
    // What is on the same terminal line before the warning: after the last \r or \n.
    const std::size_t line_start = r.output.find_last_of("\r\n", at);
    const std::string before = r.output.substr(line_start + 1, at - line_start - 1);
    EXPECT_TRUE(before.empty() || before == "\033[K") << "warning behind '" << before << "'";
    const std::size_t eol = r.output.find('\n', at);
    ASSERT_NE(eol, std::string::npos);
    // The text right after the warning, up to the next \r or \n: the redrawn line.
    const std::size_t next = r.output.find_first_of("\r\n", eol + 1);
    if (r.output.substr(eol + 1, next - eol - 1).find("frames/s") != std::string::npos) ++redrawn;
  }
  EXPECT_EQ(warnings, 2) << r.output;  // values 12 and 24
  EXPECT_GE(redrawn, 1) << r.output;
}

// The end-of-run table fits 100 columns with the longest node and type names of the
// bundled examples, and prints every type name whole.
TEST(MetricsTable, FitsOneHundredColumnsWithoutCuttingNames) {
  rgbdflow::MetricsSnapshot m;
  m.graph = "enhanced_rgbd_mapping";
  m.elapsed_s = 51.2;
  for (const auto& [name, type] : std::vector<std::pair<std::string, std::string>>{
           {"camera", "synthetic_rgbd"},
           {"trajectory_out", "trajectory"},  // the longest node name of the bundled examples
           {"traj_writer", "trajectory_writer"},
           {"boundary", "plane_boundary"},
           {"odometry", "plane_odometry"},
           {"frames", "dds_subscribe"}}) {
    rgbdflow::NodeMetrics n;
    n.name = name;
    n.type = type;
    n.steps = 300;
    n.messages_in = 1200;
    n.messages_out = 300;
    n.rate_hz = 5.9;
    n.proc_p50_ms = 123.456;
    n.proc_p99_ms = 1234.5;
    n.warnings = 12;
    m.nodes.push_back(n);
  }
  rgbdflow::EdgeMetrics e;
  e.from = "besl.registration";  // the longest edge of the bundled examples
  e.to = "trajectory.registration";
  e.delivered = 300;
  e.capacity = 4;
  e.high_water = 4;
  e.latency_p50_ms = 1234.567;
  e.latency_p99_ms = 12345.678;
  m.edges.push_back(e);
  const std::string t = rgbdflow::summary_table(m);
  std::size_t start = 0, lines = 0;
  while (start < t.size()) {
    const std::size_t end = t.find('\n', start);
    const std::string line = t.substr(start, end - start);
    EXPECT_LE(line.size(), 100u) << line;
    ++lines;
    start = end + 1;
  }
  EXPECT_EQ(lines, 1u + 1u + 6u + 1u + 1u);
  for (const char* type : {"synthetic_rgbd", "trajectory_writer", "plane_boundary", "dds_subscribe"})
    EXPECT_NE(t.find(std::string(" ") + type + " "), std::string::npos) << t;
  EXPECT_NE(t.find("besl.registration -> trajectory.registration "), std::string::npos) << t;
}

TEST_F(CliTest, RunFailureExits3AndNamesTheNode) {
  const std::string path = write("fail.yaml", R"(graph: fail
nodes:
  count:
    type: test_count
  bad:
    type: test_fail_at
    params: { at: 4 }
    inputs: { in: count.out }
  sum:
    type: test_sum_file
    inputs: { in: bad.out }
)");
  const Result r = rgbdflow("run --quiet '" + path + "' --out '" + dir_.string() + "'");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("node 'bad' (type test_fail_at)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bad value 4"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "sum.txt"));  // the sink still flushed
}

TEST_F(CliTest, SigintExits4) {
  const fs::path started = dir_ / "started";
  const std::string path = write("slow.yaml", R"(graph: slow
nodes:
  count:
    type: test_count
    params: { n: 100000, period_ms: 5, started_file: ')" +
                                                  started.string() + R"(' }
  sum:
    type: test_sum_file
    inputs: { in: count.out }
)");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::setenv("RGBDFLOW_PLUGIN_PATH", RGBDFLOW_TEST_PLUGIN_DIR, 1);
    const std::string out = dir_.string();
    std::freopen("/dev/null", "w", stdout);
    std::freopen((dir_ / "stderr.txt").c_str(), "w", stderr);
    ::execl(RGBDFLOW_CLI, RGBDFLOW_CLI, "run", "--quiet", path.c_str(), "--out", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Interrupt once the graph runs (the signal handlers are installed by then).
  for (int i = 0; i < 2000 && !fs::exists(started); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(started));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 4);
  std::ifstream err(dir_ / "stderr.txt");
  const std::string err_text((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(err_text.find("interrupted"), std::string::npos) << err_text;
  std::ifstream sum(dir_ / "sum.txt");
  std::int64_t value = -1;
  sum >> value;
  EXPECT_GT(value, 0);  // flushed on Ctrl-C with what it had
}

TEST_F(CliTest, NodesListsTypesAndInspectDescribesOne) {
  // A plugin directory with one good plugin and one broken one.
  const fs::path plugins = dir_ / "plugins";
  fs::create_directories(plugins);
  fs::copy_file(fs::path(RGBDFLOW_TEST_PLUGIN_DIR) / "rgbdflow_node_test_count.so",
                plugins / "rgbdflow_node_test_count.so");
  // The default search path also holds the build tree's plugins, so only what this
  // test controls is asserted: its plugins, and exit code 2 exactly when some failed.
  Result r = rgbdflow("nodes", plugins.string());
  {
    // The name column is as wide as the longest type name on the search path.
    const auto at = r.output.find("  test_count ");
    ASSERT_NE(at, std::string::npos) << r.output;
    const std::string line = r.output.substr(at, r.output.find('\n', at) - at);
    EXPECT_NE(line.find(" Emits the integers 0 .. n-1."), std::string::npos) << line;
  }
  const bool others_failed = r.output.find("Plugins that failed to load") != std::string::npos;
  EXPECT_EQ(r.exit_code, others_failed ? 2 : 0) << r.output;
  EXPECT_EQ(r.output.find(plugins.string() + "/"), std::string::npos) << r.output;  // ours loaded
  write("plugins/rgbdflow_node_garbage.so", "not a shared object");
  r = rgbdflow("nodes", plugins.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("test_count"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Plugins that failed to load ("), std::string::npos) << r.output;
  EXPECT_NE(r.output.find((plugins / "rgbdflow_node_garbage.so").string()), std::string::npos) << r.output;

  r = rgbdflow("inspect test_count");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Node type: test_count"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("source"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("out  Int  0, 1, 2, ..."), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("int. Range: 0 - 1e+06. Default: 10"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Unit: ms"), std::string::npos) << r.output;

  r = rgbdflow("inspect test_cont");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown node type 'test_cont' (did you mean 'test_count'?)"), std::string::npos)
      << r.output;
}

// Hostile files and plugins --------------------------------------------------------

TEST_F(CliTest, TruncatedPluginIsRefusedByEveryCommand) {
  // The repro of a truncated copy of a real plugin: a refusal naming it, exit 2, never SIGBUS.
  const fs::path plugins = dir_ / "plugins";
  fs::create_directories(plugins);
  const fs::path cut = plugins / "rgbdflow_node_test_count.so";
  fs::copy_file(fs::path(RGBDFLOW_TEST_PLUGIN_DIR) / "rgbdflow_node_test_count.so", cut);
  fs::resize_file(cut, 8192);
  const std::string path = write("g.yaml", kValidGraph);
  const std::string refusal = "refusing plugin " + cut.string() + ": truncated";
  for (const std::string& cmd :
       {"validate '" + path + "'", "run --quiet '" + path + "' --out '" + dir_.string() + "'",
        std::string("nodes"), std::string("inspect test_count")}) {
    const Result r = rgbdflow(cmd, plugins.string() + ":" + RGBDFLOW_TEST_PLUGIN_DIR);
    EXPECT_EQ(r.exit_code, 2) << cmd << ":\n" << r.output;
    EXPECT_NE(r.output.find(refusal), std::string::npos) << cmd << ":\n" << r.output;
  }
  const Result r = rgbdflow("validate '" + path + "'", plugins.string() + ":" + RGBDFLOW_TEST_PLUGIN_DIR);
  EXPECT_NE(
      r.output.find(path + ":4:11: error: node 'count': cannot load node type 'test_count': " + refusal),
      std::string::npos)
      << r.output;
}

TEST_F(CliTest, PluginThatRegistersAnotherTypeIsNamed) {
  const fs::path plugins = dir_ / "plugins";
  fs::create_directories(plugins);
  fs::copy_file(fs::path(RGBDFLOW_TEST_PLUGIN_DIR) / "rgbdflow_node_test_sum_file.so",
                plugins / "rgbdflow_node_test_count.so");
  const std::string path = write("g.yaml", kValidGraph);
  const Result r = rgbdflow("validate '" + path + "'", plugins.string() + ":" + RGBDFLOW_TEST_PLUGIN_DIR);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("loaded but does not provide node type 'test_count': it registered node types "
                          "'test_sum_file'"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("did you mean 'test_count'"), std::string::npos) << r.output;
}

TEST_F(CliTest, UnusableSearchPathEntryIsWarnedAbout) {
  const std::string not_a_dir = write("plain_file", "x");
  const std::string path = write("g.yaml", kValidGraph);
  const Result r = rgbdflow("validate '" + path + "'", not_a_dir + ":" + RGBDFLOW_TEST_PLUGIN_DIR);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: plugin search path entry " + not_a_dir + " is skipped: not a directory"),
            std::string::npos)
      << r.output;
}

TEST_F(CliTest, ThreadsOutOfRangeIsAUsageError) {
  const std::string path = write("g.yaml", kValidGraph);
  for (const char* n : {"40000", "-1", "1025", "x"}) {
    const Result r = rgbdflow("run --quiet '" + path + "' --out '" + dir_.string() + "' --threads " + n);
    EXPECT_EQ(r.exit_code, 1) << n << ":\n" << r.output;
    EXPECT_NE(r.output.find("--threads: '" + std::string(n) +
                            "' is not a thread count: expected an integer from 0 (one worker per hardware "
                            "thread) to 1024"),
              std::string::npos)
        << n << ":\n"
        << r.output;
  }
  const Result r = rgbdflow("run --quiet '" + path + "' --out '" + dir_.string() + "' --threads 1024");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(CliTest, IntegerOverridePastItsTypeIsRefused) {
  const std::string path = write("fail.yaml", R"(graph: fail
nodes:
  count:
    type: test_count
  bad:
    type: test_fail_at
    inputs: { in: count.out }
  sum:
    type: test_sum_file
    inputs: { in: bad.out }
)");
  for (const char* v : {"4294967297", "2147483648"}) {
    const Result r = rgbdflow("validate '" + path + "' --set bad.at=" + v);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(std::string("--set bad.at=") + v + ": error: node 'bad' parameter 'at' is " + v +
                            ", expected a value of type int in [-2147483648, 2147483647]"),
              std::string::npos)
        << r.output;
  }
}

TEST_F(CliTest, LongGraphNameIsRefused) {
  const std::string path =
      write("g.yaml", "graph: " + std::string(300, 'x') + std::string(kValidGraph).substr(10));
  const Result r = rgbdflow("validate '" + path + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(path + ":1:8: error: bad graph name"), std::string::npos) << r.output;
}

TEST_F(CliTest, SecondSigintExits4) {
  const fs::path started = dir_ / "started";
  const std::string path = write("slow.yaml", R"(graph: slow
nodes:
  count:
    type: test_count
    params: { n: 100000, period_ms: 5, started_file: ')" +
                                                  started.string() + R"(' }
  sum:
    type: test_sum_file
    params: { flush_ms: 60000 }
    inputs: { in: count.out }
)");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::setenv("RGBDFLOW_PLUGIN_PATH", RGBDFLOW_TEST_PLUGIN_DIR, 1);
    const std::string out = dir_.string();
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    ::execl(RGBDFLOW_CLI, RGBDFLOW_CLI, "run", "--quiet", path.c_str(), "--out", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  for (int i = 0; i < 2000 && !fs::exists(started); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(started));
  ::kill(pid, SIGINT);  // the first: a graceful stop, which hangs in the sink's flush
  for (int i = 0; i < 2000 && !fs::exists(dir_ / "sum.txt.flushing"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(dir_ / "sum.txt.flushing"));
  ::kill(pid, SIGINT);  // the second: out at once, still "interrupted"
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 4);
}

// Node types' static parameter checks, through the real plugins of the build tree.
std::string source_file(const std::string& rel) {
  const char* src = std::getenv("RGBDFLOW_SOURCE_DIR");
  return src ? (fs::path(src) / rel).string() : std::string();
}

bool have_plugin(const std::string& type) {
  return fs::exists(fs::path(RGBDFLOW_BUILD_PLUGIN_DIR) / ("rgbdflow_node_" + type + ".so"));
}

TEST_F(CliTest, ValidateRunsVdbFusionsStaticCheck) {
  if (!have_plugin("vdb_fusion") || !have_plugin("synthetic_rgbd")) GTEST_SKIP() << "vdb_fusion not built";
  const std::string example = source_file("examples/vdb_fusion_room.yaml");
  ASSERT_TRUE(fs::exists(example)) << example;
  Result r = rgbdflow("validate '" + example + "' --set fuse.preview_pose=[1,2]");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--set fuse.preview_pose=[1,2]: error: node 'fuse' parameter 'preview_pose': "
                          "expected 0 or 7 numbers (tx ty tz qx qy qz qw), got 2 (from --set)"),
            std::string::npos)
      << r.output;
  r = rgbdflow("validate '" + example + "' --set fuse.preview_pose=[0,0,0,0,0,0,1]");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // `run` checks before constructing anything: the same error, exit 2, not 3.
  r = rgbdflow("run --quiet '" + example + "' --out '" + dir_.string() + "' --set fuse.preview_pose=[1,2]");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  // In a file: at the value.
  const std::string path = write("fuse.yaml", R"(graph: fuse
nodes:
  camera:
    type: synthetic_rgbd
  fuse:
    type: vdb_fusion
    inputs: { frame: camera.frame }
    params: { preview_pose: [1, 2, 3] }
)");
  r = rgbdflow("validate '" + path + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(
      r.output.find(path + ":8:29: error: node 'fuse' parameter 'preview_pose': expected 0 or 7 numbers"),
      std::string::npos)
      << r.output;
  // A check that needs the connected inputs: pose_source 'input' (the default) without 'pose'.
  EXPECT_NE(
      r.output.find(path + ":5:3: error: node 'fuse' parameter 'pose_source' (its default): 'input' needs "
                           "input 'pose' connected"),
      std::string::npos)
      << r.output;
  r = rgbdflow("run --quiet '" + example + "' --out '" + dir_.string() + "' --set fuse.pose_source=input");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--set fuse.pose_source=input: error: node 'fuse' parameter 'pose_source': 'input' "
                          "needs input 'pose' connected"),
            std::string::npos)
      << r.output;
  // Re-integration needs the final poses connected.
  r = rgbdflow("validate '" + example + "' --set fuse.reintegrate=final");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--set fuse.reintegrate=final: error: node 'fuse' parameter 'reintegrate': 'final' "
                          "needs input 'final_pose' connected"),
            std::string::npos)
      << r.output;
  // An integer beyond int's range, on the real source.
  r = rgbdflow("validate '" + example + "' --set camera.frames=4294967297");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("node 'camera' parameter 'frames' is 4294967297, expected a value of type int in"),
            std::string::npos)
      << r.output;
}

TEST_F(CliTest, ValidateRunsDdsSubscribesStaticCheck) {
  if (!have_plugin("dds_subscribe") || !have_plugin("gt_pose")) GTEST_SKIP() << "dds_subscribe not built";
  const std::string path = write("sub.yaml", R"(graph: sub
nodes:
  frames:
    type: dds_subscribe
    params: { topic: '', type: RgbdFrame }
  truth:
    type: gt_pose
    inputs: { frame: frames.frame }
)");
  const Result r = rgbdflow("validate '" + path + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(
      r.output.find(path + ":5:22: error: node 'frames' parameter 'topic': invalid DDS topic name '': is "
                           "empty"),
      std::string::npos)
      << r.output;
}

TEST_F(CliTest, ExtensionCheckReportsAtTheOption) {
  if (!fs::exists(fs::path(RGBDFLOW_BUILD_PLUGIN_DIR) / "rgbdflow_ext_dds.so")) GTEST_SKIP() << "no dds";
  const std::string path = write("pub.yaml", R"(graph: pub
nodes:
  count:
    type: test_count
  sum:
    type: test_sum_file
    inputs: { in: count.out }
extensions:
  dds: { transport: loopback,
         telemetri: on,
         telemetry: maybe }
)");
  const Result r = rgbdflow("validate '" + path + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(path + ":10:21: error: extension 'dds': unknown option 'telemetri'"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(path + ":11:21: error: extension 'dds': option 'telemetry': expected on or off"),
            std::string::npos)
      << r.output;
}

TEST_F(CliTest, DotDrawsTheGraph) {
  const std::string path = write("dot.yaml", kValidGraph);
  const Result r = rgbdflow("dot '" + path + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"count\" -> \"sum\" [label=\"out -> in\"]"), std::string::npos) << r.output;
}

}  // namespace
