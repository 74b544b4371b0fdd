// `rgbdflow monitor`: live telemetry of every graph on a DDS domain (a refreshing
// table on a terminal, one key=value line per node / edge / topic when piped), or
// `--topic NAME` to echo any rgbdflow topic in readable form. The DDS code lives in
// plugins/dds (rgbdflow_dds); no Fast DDS header is included here.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "commands.hpp"

#ifdef RGBDFLOW_HAVE_DDS
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>

#include "rgbdflow/dds/monitor.hpp"

namespace rgbdflow::cli {
namespace {

std::atomic<bool> g_interrupted{false};
void on_signal(int) { g_interrupted = true; }

struct MonitorArgs {
  int domain = -1;  ///< -1: $RGBDFLOW_DDS_DOMAIN or 0
  std::string transport = "loopback";
  std::string profile;
  std::string topic;
  std::string graph;  ///< only this graph's telemetry
  bool once = false;
  long count = 0;        ///< stop after N updates (0: never)
  double timeout_s = 0;  ///< stop after S seconds (0: never)
  bool lines = false;    ///< line output even on a terminal
};

/// Thread-safe hand-over from DDS callbacks to the printing (main) thread.
template <class T>
class Inbox {
 public:
  void push(T v) {
    {
      std::lock_guard<std::mutex> lock(m_);
      q_.push_back(std::move(v));
    }
    cv_.notify_one();
  }
  bool pop(T& out, std::chrono::milliseconds wait) {
    std::unique_lock<std::mutex> lock(m_);
    if (!cv_.wait_for(lock, wait, [this] { return !q_.empty(); })) return false;
    out = std::move(q_.front());
    q_.pop_front();
    return true;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<T> q_;
};

int run_monitor(const MonitorArgs& a) {
  std::map<std::string, std::string> o{{"transport", a.transport}};
  if (a.domain >= 0) o["domain"] = std::to_string(a.domain);
  if (!a.profile.empty()) o["profile"] = a.profile;
  const dds::DdsOptions options = dds::DdsOptions::from_map(o);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const long limit = a.once ? 1 : a.count;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.timeout_s);
  auto expired = [&] {
    return g_interrupted || (a.timeout_s > 0 && std::chrono::steady_clock::now() >= deadline);
  };
  long updates = 0;

  if (!a.topic.empty()) {
    Inbox<std::string> inbox;
    dds::TopicEcho echo(options, a.topic, [&](const std::string& line) { inbox.push(line); });
    std::string line;
    while (!expired() && (limit == 0 || updates < limit)) {
      if (!inbox.pop(line, std::chrono::milliseconds(50))) continue;
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
      if (line.rfind('#', 0) != 0) ++updates;
    }
    return updates > 0 ? kExitOk : kExitRuntimeFailure;
  }

  const bool table = !a.lines && isatty(STDOUT_FILENO);
  Inbox<dds::TelemetryRecord> inbox;
  dds::TelemetrySubscriber sub(options, [&](const dds::TelemetryRecord& r) {
    if (a.graph.empty() || r.graph == a.graph) inbox.push(r);
  });
  std::map<std::string, dds::TelemetryRecord> latest;  // by graph@host:pid
  if (table) std::printf("\033[H\033[2J%s", dds::format_table({}).c_str());
  dds::TelemetryRecord r;
  while (!expired() && (limit == 0 || updates < limit)) {
    if (!inbox.pop(r, std::chrono::milliseconds(50))) continue;
    ++updates;
    if (table) {
      latest[r.key()] = r;
      std::vector<dds::TelemetryRecord> all;
      for (const auto& [key, rec] : latest) all.push_back(rec);
      std::printf("\033[H\033[2J%s", dds::format_table(all).c_str());
    } else {
      for (const auto& line : dds::format_lines(r)) std::printf("%s\n", line.c_str());
    }
    std::fflush(stdout);
    if (!a.graph.empty() && r.end_of_stream) break;  // the watched graph stopped
  }
  return updates > 0 ? kExitOk : kExitRuntimeFailure;
}

}  // namespace

void add_monitor_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<MonitorArgs>();
  CLI::App* cmd = app.add_subcommand(
      "monitor", "Show the live telemetry of every graph on a DDS domain, or echo one topic (--topic)");
  cmd->add_option("--domain", args->domain, "DDS domain id (default: $RGBDFLOW_DDS_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  cmd->add_option("--transport", args->transport, "loopback | shm | udp | default | profile")
      ->check(CLI::IsMember({"loopback", "shm", "udp", "default", "profile"}));
  cmd->add_option("--profile", args->profile, "Fast DDS XML profile file");
  cmd->add_option("--topic", args->topic, "echo this topic instead (type found by discovery)");
  cmd->add_option("--graph", args->graph, "only telemetry of the graph with this name; exit when it stops");
  cmd->add_flag("--once", args->once, "exit after the first update");
  cmd->add_option("--count", args->count, "exit after N updates (telemetry samples or echoed samples)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--timeout", args->timeout_s, "exit after S seconds (exit code 3 if nothing arrived)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--lines", args->lines, "one line per node/edge/topic even on a terminal");
  cmd->callback([args, &exit_code] { exit_code = run_monitor(*args); });
}

}  // namespace rgbdflow::cli

#else  // built without DDS

namespace rgbdflow::cli {
void add_monitor_command(CLI::App& app, int& exit_code) {
  CLI::App* cmd = app.add_subcommand("monitor", "Live telemetry over DDS (this build has no DDS support)");
  cmd->allow_extras();
  cmd->callback([&exit_code] {
    std::fprintf(stderr, "rgbdflow monitor: built with RGBDFLOW_BUILD_DDS=OFF\n");
    exit_code = kExitUsage;
  });
}
}  // namespace rgbdflow::cli

#endif
