// `rgbdflow monitor`: live telemetry of every graph on a DDS domain (a refreshing
// table on a terminal, one key=value line per node / edge / topic when piped), or
// `--topic NAME` to echo any rgbdflow topic in readable form. The DDS code lives in
// plugins/dds (rgbdflow_dds); no Fast DDS header is included here.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "commands.hpp"

#ifdef RGBDFLOW_HAVE_DDS
#include <unistd.h>

#include <algorithm>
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
  bool stay = false;     ///< keep running after the end of stream
  std::string naming = "rgbdflow";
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

/// Status lines on stderr (stdout stays the data): what is being waited for, so
/// that the monitor is never silent while nothing arrives.
void status(const std::string& message, const std::string& where) {
  std::fprintf(stderr, "rgbdflow monitor: %s (%s)\n", message.c_str(), where.c_str());
  std::fflush(stderr);
}

int run_monitor(const MonitorArgs& a) {
  std::map<std::string, std::string> o{{"transport", a.transport}};
  if (a.domain >= 0) o["domain"] = std::to_string(a.domain);
  if (!a.profile.empty()) o["profile"] = a.profile;
  o["naming"] = a.naming;
  const dds::DdsOptions options = dds::DdsOptions::from_map(o);
  const std::string where = "domain " + std::to_string(options.domain) + ", transport " + options.transport;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const long limit = a.once ? 1 : a.count;
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration<double>(a.timeout_s);
  auto expired = [&] { return g_interrupted || (a.timeout_s > 0 && Clock::now() >= deadline); };
  // "Nothing yet" is said after 2 s and again every 10 s while it stays true.
  auto next_notice = start + std::chrono::seconds(2);
  auto notice_due = [&] {
    if (Clock::now() < next_notice) return false;
    next_notice = Clock::now() + std::chrono::seconds(10);
    return true;
  };
  long updates = 0;

  if (!a.topic.empty()) {
    Inbox<std::string> inbox;
    dds::TopicEcho echo(options, a.topic, [&](const std::string& line) { inbox.push(line); });
    std::string line;
    bool announced = false, eos = false;
    while (!expired() && (limit == 0 || updates < limit)) {
      if (!inbox.pop(line, std::chrono::milliseconds(50))) {
        const dds::EchoStatus st = echo.status();
        if (!announced && st.matched > 0) {
          announced = true;
          std::fprintf(stderr,
                       "rgbdflow monitor: topic '%s': type %s, %s, %s; samples written before this "
                       "reader matched are %s\n",
                       a.topic.c_str(), st.type.c_str(), st.reliable ? "reliable" : "best effort",
                       st.transient_local ? "transient local" : "volatile",
                       st.transient_local ? "replayed up to the writer's history depth" : "not delivered");
          std::fflush(stderr);
        }
        if (st.end_of_stream || eos) {
          eos = true;
          if (!a.stay) break;
        } else if (!st.type.empty() && st.matched == 0 && st.writers_discovered == 0 && !a.stay) {
          std::fprintf(stderr, "rgbdflow monitor: every writer of '%s' is gone (no end-of-stream marker)\n",
                       a.topic.c_str());
          break;
        } else if (st.matched == 0 && notice_due()) {
          if (st.type.empty())
            status("no writer of topic '" + a.topic + "' discovered yet", where);
          else
            status("topic '" + a.topic + "' discovered, waiting for its reader to match", where);
        }
        continue;
      }
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
      if (line.rfind('#', 0) == 0) continue;
      if (line.find(" END_OF_STREAM") != std::string::npos) {
        eos = true;
        if (!a.stay) break;
        continue;
      }
      ++updates;
    }
    if (eos)
      std::fprintf(stderr, "rgbdflow monitor: end of stream on '%s' after %ld samples\n", a.topic.c_str(),
                   updates);
    return updates > 0 || eos ? kExitOk : kExitRuntimeFailure;
  }

  const bool table = !a.lines && isatty(STDOUT_FILENO);
  Inbox<dds::TelemetryRecord> inbox;
  dds::TelemetrySubscriber sub(options, [&](const dds::TelemetryRecord& r) {
    if (a.graph.empty() || r.graph == a.graph) inbox.push(r);
  });
  std::map<std::string, dds::TelemetryRecord> latest;  // by graph@host:pid
  std::map<std::string, bool> ended;                   // by graph@host:pid
  if (table) std::printf("\033[H\033[2J%s", dds::format_table({}).c_str());
  dds::TelemetryRecord r;
  while (!expired() && (limit == 0 || updates < limit)) {
    if (!inbox.pop(r, std::chrono::milliseconds(50))) {
      if (latest.empty() && notice_due())
        status(a.graph.empty() ? std::string("no graph's telemetry discovered yet")
                               : "no telemetry of graph '" + a.graph + "' discovered yet",
               where + (sub.writers() > 0 ? ", a telemetry writer is matched" : ""));
      continue;
    }
    ++updates;
    latest[r.key()] = r;
    ended[r.key()] = r.end_of_stream;
    if (table) {
      std::vector<dds::TelemetryRecord> all;
      for (const auto& [key, rec] : latest) all.push_back(rec);
      std::printf("\033[H\033[2J%s", dds::format_table(all).c_str());
    } else {
      for (const auto& line : dds::format_lines(r)) std::printf("%s\n", line.c_str());
    }
    std::fflush(stdout);
    // Every graph seen so far has stopped: done, unless asked to stay for more.
    const bool all_ended = std::all_of(ended.begin(), ended.end(), [](const auto& e) { return e.second; });
    if (all_ended && !a.stay) {
      std::fprintf(stderr, "rgbdflow monitor: end of stream of %zu graph(s)\n", ended.size());
      break;
    }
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
  cmd->add_option("--naming", args->naming,
                  "names on the wire: rgbdflow, or ros2 (as the graph's dds naming)")
      ->check(CLI::IsMember({"rgbdflow", "ros2"}));
  cmd->add_option("--topic", args->topic, "echo this topic instead (type found by discovery)");
  cmd->add_option("--graph", args->graph, "only telemetry of the graph with this name; exit when it stops");
  cmd->add_flag("--once", args->once, "exit after the first update");
  cmd->add_option("--count", args->count, "exit after N updates (telemetry samples or echoed samples)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--timeout", args->timeout_s, "exit after S seconds (exit code 3 if nothing arrived)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--lines", args->lines, "one line per node/edge/topic even on a terminal");
  cmd->add_flag("--stay", args->stay,
                "keep running after the end of stream (default: exit when every graph seen has stopped, or "
                "when the echoed topic's end-of-stream marker arrived or its writers are gone)");
  cmd->callback([args, &exit_code] { exit_code = run_monitor(*args); });
}

}  // namespace rgbdflow::cli

#else  // built without DDS

namespace rgbdflow::cli {
void add_monitor_command(CLI::App& app, int& exit_code) {
  CLI::App* cmd = app.add_subcommand("monitor", "Live telemetry over DDS (this build has no DDS support)");
  cmd->allow_extras();
  cmd->callback([&exit_code] {
    std::fprintf(stderr,
                 "rgbdflow monitor: this rgbdflow was built with RGBDFLOW_BUILD_DDS=OFF; install Fast DDS "
                 "(tools/setup --dds) and reconfigure with -DRGBDFLOW_BUILD_DDS=ON\n");
    exit_code = kExitUsage;
  });
}
}  // namespace rgbdflow::cli

#endif
