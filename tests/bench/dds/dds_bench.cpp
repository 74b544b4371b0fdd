// dds_bench: rgbdflow DDS publishing vs a minimal raw Fast DDS publisher/subscriber,
// same payload (640x480 RGB-D: BGR8 colour + float depth, 2.15 MB), same QoS
// (the plugin's defaults for frames: best_effort, KEEP_LAST 2, asynchronous
// publishing), same transport (loopback: shared memory + UDPv4 127.0.0.1), subscriber
// in a second process. For each target rate both paths run in turn; a rate is
// "sustained" when every frame arrived. Then: CPU time of the telemetry path.
//
//   dds_bench [--seconds 1.5] [--rates 15,30,45,60,90,120,240] [--domain N]
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "image_codec.hpp"
#include "participant.hpp"
#include "rgbdflow/dds/dds.hpp"
#include "rgbdflow/dds/extension.hpp"
#include "rgbdflow/dds/monitor.hpp"
#include "rgbdflow/types/rgbd.hpp"
#include "rgbdflow_msgs/ImagePubSubTypes.h"

extern char** environ;
using namespace rgbdflow;
namespace fdds = eprosima::fastdds::dds;
namespace rdds = rgbdflow::dds;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kW = 640, kH = 480;

RgbdFrame make_frame() {
  RgbdFrame f;
  f.color = cv::Mat(kH, kW, CV_8UC3);
  f.depth = cv::Mat(kH, kW, CV_32FC1);
  cv::randu(f.color, 0, 255);
  cv::randu(f.depth, 0.3, 4.0);
  f.color_camera = {kW, kH, 525, 525, 319.5, 239.5};
  f.depth_camera = f.color_camera;
  f.source = "bench";
  return f;
}

std::string self_path() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  buf[n > 0 ? n : 0] = '\0';
  return buf;
}

pid_t spawn(const std::vector<std::string>& argv, int* out_fd) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  close(fds[1]);
  *out_fd = fds[0];
  return pid;
}

/// Reads up to and including the first "ready" line of the child.
void wait_ready(int fd) {
  std::string s;
  char c;
  while (read(fd, &c, 1) == 1) {
    s += c;
    if (s.size() >= 6 && s.compare(s.size() - 6, 6, "ready\n") == 0) return;
  }
}

std::string read_all(int fd) {
  std::string s;
  char buf[4096];
  ssize_t n;
  while ((n = read(fd, buf, sizeof buf)) > 0) s.append(buf, static_cast<std::size_t>(n));
  close(fd);
  return s;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

// ---- subscriber process ----------------------------------------------------------------

/// Reads until the end-of-stream marker or 2 s without data; prints one result line.
int run_subscriber(const std::string& mode, int domain, const std::string& topic, bool reliable) {
  rdds::DdsOptions o;
  o.domain = domain;
  std::vector<double> lat_ms;
  std::uint64_t received = 0;
  auto last = Clock::now();
  auto first = last;
  bool eos = false;
  // Up to 30 s for the first frame (discovery on a loaded machine), then 2 s idle ends it.
  auto running = [&] {
    return !eos && (received == 0 ? Clock::now() - last < std::chrono::seconds(30)
                                  : Clock::now() - last < std::chrono::seconds(2));
  };
  if (mode == "rgbdflow") {
    rdds::ReaderSettings rs;
    rs.reliable = reliable;
    rs.depth = reliable ? 256 : 16;  // reliable: never overwrite in the reader (lossless test)
    rdds::PacketReader reader(o, topic, "RgbdFrame", rs);
    std::printf("ready\n");
    std::fflush(stdout);
    while (running()) {
      if (auto p = reader.take(0.05)) {
        // Latency: graph emission (stamp) -> RgbdFrame rebuilt in this process.
        lat_ms.push_back(static_cast<double>(rdds::realtime_ns() - p->header().stamp_ns) * 1e-6);
        if (received++ == 0) first = Clock::now();
        last = Clock::now();
      }
      eos = reader.end_of_stream();
    }
  } else {
    auto participant = rdds::make_participant(o, "raw_sub");
    fdds::TypeSupport type(new msgs::RgbdImagePubSubType());
    type.register_type(participant.get());
    auto* t = participant->create_topic(topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
    qos.reliability().kind = reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
    qos.history().depth = reliable ? 256 : 16;
    qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    auto* reader = sub->create_datareader(t, qos);
    std::printf("ready\n");
    std::fflush(stdout);
    msgs::RgbdImage sample;
    fdds::SampleInfo info;
    while (running()) {
      reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50000000));
      while (reader->take_next_sample(&sample, &info) ==
             eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        if (sample.header().end_of_stream()) {
          eos = true;
          break;
        }
        lat_ms.push_back(static_cast<double>(rdds::realtime_ns() - sample.header().stamp_ns()) * 1e-6);
        if (received++ == 0) first = Clock::now();
        last = Clock::now();
      }
    }
    sub->delete_datareader(reader);
    participant->delete_subscriber(sub);
    participant->delete_topic(t);
  }
  std::printf("result received=%llu p50_ms=%.3f p99_ms=%.3f span_s=%.4f\n",
              static_cast<unsigned long long>(received), percentile(lat_ms, 0.5), percentile(lat_ms, 0.99),
              std::chrono::duration<double>(last - first).count());
  return 0;
}

// ---- publishers ---------------------------------------------------------------------------

struct StepResult {
  std::uint64_t sent = 0, received = 0;
  double p50_ms = 0, p99_ms = 0, achieved_hz = 0;
  double span_s = 0;  ///< first to last frame received
  std::uint64_t dropped_queue = 0;
};

/// Paces `count` frames at `rate_hz` (0 = as fast as possible) through `send(i)`.
template <class Send>
double pace(int count, double rate_hz, Send send) {
  const auto t0 = Clock::now();
  for (int i = 0; i < count; ++i) {
    if (rate_hz > 0) std::this_thread::sleep_until(t0 + std::chrono::duration<double>(i / rate_hz));
    send(i);
  }
  return count / std::chrono::duration<double>(Clock::now() - t0).count();
}

/// One step: `rate_hz` (0 = as fast as possible) for `seconds` (or `count_override`
/// frames). reliable: both paths RELIABLE + KEEP_ALL bounded at 8 samples (lossless by
/// protocol; rgbdflow's queue holds every frame), else the plugin's frame defaults.
StepResult run_step(const std::string& mode, int domain, double rate_hz, double seconds,
                    const RgbdFrame& frame, bool reliable = false, int count_override = 0) {
  const std::string topic = "bench/" + mode + "_frame";
  int fd = -1;
  const pid_t child = spawn(
      {self_path(), "--sub", mode, std::to_string(domain), topic, reliable ? "reliable" : "best_effort"},
      &fd);
  wait_ready(fd);  // the subscriber exists before the publisher announces itself
  StepResult r;
  const int count = count_override > 0 ? count_override : std::max(10, static_cast<int>(rate_hz * seconds));
  if (mode == "rgbdflow") {
    rdds::DdsExtension ext;
    ExtensionContext ctx;
    ctx.graph_name = "dds_bench";
    ctx.options = {{"domain", std::to_string(domain)},
                   {"telemetry", "off"},
                   {"wait_for_subscribers", "1"},
                   {"wait_timeout_s", "20"}};
    PublishRequest rq;
    rq.node = "camera";
    rq.port = "frame";
    rq.type = "RgbdFrame";
    rq.topic = topic;  // plugin defaults for frames: best_effort, depth 2, queue 4, async
    if (reliable)
      rq.options = {{"reliability", "reliable"},
                    {"history", "keep_all"},
                    {"depth", "8"},
                    {"queue", std::to_string(count)}};
    ext.configure(ctx, {rq});
    auto tap = ext.tap(rq);
    auto shared = std::make_shared<const RgbdFrame>(frame);
    r.achieved_hz = pace(count, rate_hz, [&](int i) {
      Header h;
      h.seq = static_cast<std::uint64_t>(i + 1);
      h.stamp_ns = rdds::realtime_ns();  // emission time
      tap->on_packet(make_packet<RgbdFrame>(h, shared));
    });
    ext.on_stop();
    r.dropped_queue = ext.stats().at(0).dropped_queue_full;
  } else {
    rdds::DdsOptions o;
    o.domain = domain;
    auto participant = rdds::make_participant(o, "raw_pub");
    fdds::TypeSupport type(new msgs::RgbdImagePubSubType());
    type.register_type(participant.get());
    auto* t = participant->create_topic(topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
    qos.reliability().kind = reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
    qos.history().depth = 2;
    if (reliable) {
      qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
      qos.resource_limits().max_samples = 8;
      qos.resource_limits().max_samples_per_instance = 8;
      qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 200000000);
    }
    qos.publish_mode().kind = fdds::ASYNCHRONOUS_PUBLISH_MODE;
    qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    auto* w = pub->create_datawriter(t, qos);
    fdds::PublicationMatchedStatus st;
    for (int i = 0; i < 2000 && (w->get_publication_matched_status(st), st.current_count) < 1; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(250));  // reader side matched too
    msgs::RgbdImage sample;  // the same payload, built once (a raw application's best case)
    rdds::encode_image(frame.color, "raw", 90, sample.color());
    rdds::encode_image(frame.depth, "raw", 90, sample.depth());
    r.achieved_hz = pace(count, rate_hz, [&](int i) {
      sample.header().seq(static_cast<std::uint64_t>(i + 1));
      sample.header().stamp_ns(rdds::realtime_ns());
      while (!w->write(&sample) && reliable) {
      }  // KEEP_ALL full: write again (a lossless raw publisher)
    });
    msgs::RgbdImage eos;
    eos.header().end_of_stream(true);
    w->write(&eos);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    pub->delete_datawriter(w);
    participant->delete_publisher(pub);
    participant->delete_topic(t);
  }
  r.sent = static_cast<std::uint64_t>(count);
  const std::string out = read_all(fd);
  int status = 0;
  waitpid(child, &status, 0);
  const auto pos = out.find("result ");
  if (pos != std::string::npos) {
    unsigned long long rec = 0;
    std::sscanf(out.c_str() + pos, "result received=%llu p50_ms=%lf p99_ms=%lf span_s=%lf", &rec, &r.p50_ms,
                &r.p99_ms, &r.span_s);
    r.received = rec;
  }
  return r;
}

// ---- telemetry cost -----------------------------------------------------------------------

MetricsSnapshot big_snapshot(double t) {
  MetricsSnapshot m;
  m.graph = "enhanced_rgbd_mapping";
  m.elapsed_s = t;
  for (int i = 0; i < 16; ++i) {
    NodeMetrics n;
    n.name = "node_" + std::to_string(i);
    n.type = "type_" + std::to_string(i);
    n.state = NodeState::kRunning;
    n.steps = 1000 + i;
    n.rate_hz = 30;
    n.proc_p50_ms = 2.5;
    n.proc_p99_ms = 9.0;
    m.nodes.push_back(n);
  }
  for (int i = 0; i < 24; ++i) {
    EdgeMetrics e;
    e.from = "node_" + std::to_string(i % 16) + ".out";
    e.to = "node_" + std::to_string((i + 1) % 16) + ".in";
    e.capacity = 4;
    e.depth = 1;
    m.edges.push_back(e);
  }
  return m;
}

void telemetry_cost(int domain) {
  // A monitor in a second process so that the reliable writer has a real reader.
  int fd = -1;
  const pid_t child = spawn({self_path(), "--telemetry-sub", std::to_string(domain)}, &fd);
  wait_ready(fd);
  rdds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.graph_name = "enhanced_rgbd_mapping";
  ctx.options = {{"domain", std::to_string(domain)}};
  PublishRequest rq;
  rq.node = "trajectory";
  rq.port = "pose";
  rq.type = "PoseStamped";
  rq.topic = "bench/pose";
  ext.configure(ctx, {rq});
  std::this_thread::sleep_for(std::chrono::seconds(2));  // monitor matched (loaded machine)
  constexpr int kCalls = 200;
  for (int i = 0; i < kCalls; ++i) {
    ext.on_metrics(big_snapshot(i));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double cpu_s = ext.telemetry_cpu_s();
  const auto samples = ext.telemetry_samples();
  ext.on_stop();
  kill(child, SIGTERM);
  const std::string out = read_all(fd);
  waitpid(child, nullptr, 0);
  const double per_sample_ms = 1e3 * cpu_s / std::max<double>(1, static_cast<double>(samples));
  std::printf("\ntelemetry (16 nodes, 24 edges, 1 topic; reliable, one monitor in another process):\n");
  std::printf(
      "  %llu samples written, CPU (conversion on the executor thread + writer thread) %.3f ms/sample\n",
      static_cast<unsigned long long>(samples), per_sample_ms);
  std::printf("  at the default 1 Hz: %.4f %% of one core (target < 1 %%)   monitor received: %s\n",
              per_sample_ms / 1000.0 * 100.0, out.empty() ? "?" : out.substr(0, out.find('\n')).c_str());
}

int run_telemetry_sub(int domain) {
  rdds::DdsOptions o;
  o.domain = domain;
  std::atomic<int> n{0};
  rdds::TelemetrySubscriber sub(o, [&](const rdds::TelemetryRecord&) { ++n; });
  std::printf("ready\n");
  std::fflush(stdout);
  static std::atomic<bool> stop{false};
  signal(SIGTERM, [](int) { stop = true; });
  while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::printf("%d records\n", n.load());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 5 && std::strcmp(argv[1], "--sub") == 0)
    return run_subscriber(argv[2], std::atoi(argv[3]), argv[4],
                          argc > 5 && std::strcmp(argv[5], "reliable") == 0);
  if (argc >= 3 && std::strcmp(argv[1], "--telemetry-sub") == 0) return run_telemetry_sub(std::atoi(argv[2]));
  double seconds = 1.5;
  std::vector<double> rates = {15, 30, 45, 60, 90, 120, 240};
  int domain = 150 + static_cast<int>(getpid() % 50);
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--seconds") seconds = std::atof(argv[i + 1]);
    if (k == "--domain") domain = std::atoi(argv[i + 1]);
    if (k == "--rates") {
      rates.clear();
      for (char* tok = std::strtok(argv[i + 1], ","); tok; tok = std::strtok(nullptr, ","))
        rates.push_back(std::atof(tok));
    }
  }
  const RgbdFrame frame = make_frame();
  std::printf(
      "dds_bench: 640x480 RGB-D (BGR8 + float depth, %.2f MB) to a subscriber process, %.1f s per step,\n"
      "domain %d, loopback transport (shared memory + UDPv4 127.0.0.1), best_effort KEEP_LAST 2, async\n\n",
      (kW * kH * 3 + kW * kH * 4) / 1e6, seconds, domain);
  std::printf("%8s | %-40s | %-40s\n", "rate", "raw Fast DDS", "rgbdflow (tap->queue->writer->RgbdFrame)");
  std::printf("%8s | %7s %9s %9s %9s | %7s %9s %9s %9s %5s\n", "Hz", "recv", "achieved", "p50 ms", "p99 ms",
              "recv", "achieved", "p50 ms", "p99 ms", "qdrop");
  double best_raw = 0, best_rgbd = 0;
  double top_raw = 0, top_rgbd = 0;  // delivered frames per second, best step
  double p50_raw = 0, p99_raw = 0, p50_rgbd = 0, p99_rgbd = 0;
  for (double rate : rates) {
    const StepResult raw = run_step("raw", domain, rate, seconds, frame);
    const StepResult rgbd = run_step("rgbdflow", domain, rate, seconds, frame);
    std::printf("%8.0f | %3llu/%-3llu %9.1f %9.2f %9.2f | %3llu/%-3llu %9.1f %9.2f %9.2f %5llu\n", rate,
                static_cast<unsigned long long>(raw.received), static_cast<unsigned long long>(raw.sent),
                raw.achieved_hz, raw.p50_ms, raw.p99_ms, static_cast<unsigned long long>(rgbd.received),
                static_cast<unsigned long long>(rgbd.sent), rgbd.achieved_hz, rgbd.p50_ms, rgbd.p99_ms,
                static_cast<unsigned long long>(rgbd.dropped_queue));
    std::fflush(stdout);
    top_raw = std::max(top_raw, static_cast<double>(raw.received) / seconds);
    top_rgbd = std::max(top_rgbd, static_cast<double>(rgbd.received) / seconds);
    if (raw.received == raw.sent && raw.achieved_hz > 0.95 * rate) {
      best_raw = rate;
      p50_raw = raw.p50_ms;
      p99_raw = raw.p99_ms;
    }
    if (rgbd.received == rgbd.sent && rgbd.achieved_hz > 0.95 * rate) {
      best_rgbd = rate;
      p50_rgbd = rgbd.p50_ms;
      p99_rgbd = rgbd.p99_ms;
    }
  }
  std::printf(
      "\nhighest sustained rate without loss: raw %.0f Hz, rgbdflow %.0f Hz, ratio %.2fx (target >= 0.9x)\n",
      best_raw, best_rgbd, best_raw > 0 ? best_rgbd / best_raw : 0.0);
  std::printf("latency at that rate: raw p50 %.2f / p99 %.2f ms, rgbdflow p50 %.2f / p99 %.2f ms\n", p50_raw,
              p99_raw, p50_rgbd, p99_rgbd);
  std::printf(
      "highest delivered rate (received frames / s, any loss): raw %.1f Hz, rgbdflow %.1f Hz, ratio %.2fx\n",
      top_raw, top_rgbd, top_raw > 0 ? top_rgbd / top_raw : 0.0);

  // Lossless throughput: reliable, KEEP_ALL (8 samples), 150 frames as fast as possible.
  std::printf("\nreliable lossless throughput (150 frames as fast as possible, RELIABLE + KEEP_ALL 8):\n");
  for (const char* mode : {"raw", "rgbdflow"}) {
    const StepResult r = run_step(mode, domain, 0, 0, frame, true, 150);
    const double hz = r.span_s > 0 ? static_cast<double>(r.received - 1) / r.span_s : 0.0;
    std::printf("  %-9s received %llu/%llu, %.1f frames/s, latency p50 %.2f / p99 %.2f ms\n", mode,
                static_cast<unsigned long long>(r.received), static_cast<unsigned long long>(r.sent), hz,
                r.p50_ms, r.p99_ms);
    if (std::string(mode) == "raw")
      top_raw = hz;
    else
      top_rgbd = hz;
  }
  std::printf("  ratio rgbdflow / raw: %.2fx (target >= 0.9x)\n", top_raw > 0 ? top_rgbd / top_raw : 0.0);
  telemetry_cost(domain);
  return 0;
}
