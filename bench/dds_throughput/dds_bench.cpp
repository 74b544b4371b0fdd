// dds_bench: rgbdflow DDS publishing vs a minimal raw Fast DDS publisher/subscriber,
// same payload (640x480 RGB-D: BGR8 colour + float depth, 2.15 MB), same QoS
// (the plugin's defaults for frames: best_effort, KEEP_LAST 2, asynchronous
// publishing), same transport (loopback: shared memory + UDPv4 127.0.0.1), subscriber
// in a second process. For each target rate both paths run in turn; a rate is
// "sustained" when every frame arrived. Then: CPU time of the telemetry path.
//
//   dds_bench [--seconds 1.5] [--rates 15,30,45,60,90,120,240] [--domain N]
//             [--transport loopback|shm|udp] [--reliable-frames 150 (0: skip)] [--telemetry on|off]
//             [--repeat N (raw/rgbdflow pairs per rate; medians and ranges are printed)]
//             [--sub raw|rgbdflow (diagnosis: the same subscriber kind for both publishers)]
#include <signal.h>
#include <sys/resource.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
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

#include <fastdds/rtps/common/SerializedPayload.h>

#include "direct_types.hpp"
#include "image_codec.hpp"
#include "participant.hpp"
#include "rgbdflow/dds/dds.hpp"
#include "rgbdflow/dds/extension.hpp"
#include "rgbdflow/dds/monitor.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow_msgs/ImagePubSubTypes.h"
#include "types.hpp"

extern char** environ;
using namespace rgbdflow;
namespace fdds = eprosima::fastdds::dds;
namespace rdds = rgbdflow::dds;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kW = 640, kH = 480;
std::string g_transport = "loopback";  ///< --transport: loopback | shm | udp (both paths, both processes)
std::string g_sub_mode;  ///< --sub raw|rgbdflow: one subscriber kind for both publishers (diagnosis)

/// CPU time (user + system, every thread) of this process so far [s].
double process_cpu_s() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

/// Minor page faults of this process so far (first touches of freshly mapped memory).
double process_faults() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_minflt);
}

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
  o.transport = g_transport;
  double cpu0 = 0, faults0 = 0;  // process CPU and page faults when the first frame arrived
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
        if (received++ == 0) {
          first = Clock::now();
          cpu0 = process_cpu_s();
          faults0 = process_faults();
        }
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
        if (received++ == 0) {
          first = Clock::now();
          cpu0 = process_cpu_s();
          faults0 = process_faults();
        }
        last = Clock::now();
      }
    }
    sub->delete_datareader(reader);
    participant->delete_subscriber(sub);
    participant->delete_topic(t);
  }
  // CPU per frame after the first one (discovery and start-up excluded); the idle
  // tail (<= 2 s of 50 ms waits) adds a few ms in total.
  const double n = received > 1 ? static_cast<double>(received - 1) : 1.0;
  const double cpu_ms = received > 1 ? 1e3 * (process_cpu_s() - cpu0) / n : 0.0;
  const double faults = received > 1 ? (process_faults() - faults0) / n : 0.0;
  std::printf("result received=%llu p50_ms=%.3f p99_ms=%.3f span_s=%.4f cpu_ms=%.4f faults=%.1f\n",
              static_cast<unsigned long long>(received), percentile(lat_ms, 0.5), percentile(lat_ms, 0.99),
              std::chrono::duration<double>(last - first).count(), cpu_ms, faults);
  return 0;
}

// ---- publishers ---------------------------------------------------------------------------

struct StepResult {
  std::uint64_t sent = 0, received = 0;
  double p50_ms = 0, p99_ms = 0, achieved_hz = 0;
  double span_s = 0;  ///< first to last frame received
  std::uint64_t dropped_queue = 0;
  double pub_cpu_ms = 0;                  ///< publisher process CPU per frame sent (every thread) [ms]
  double sub_cpu_ms = 0;                  ///< subscriber process CPU per frame received [ms]
  double pub_faults = 0, sub_faults = 0;  ///< minor page faults per frame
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
  const pid_t child =
      spawn({self_path(), "--sub", g_sub_mode.empty() ? mode : g_sub_mode, std::to_string(domain), topic,
             reliable ? "reliable" : "best_effort", g_transport},
            &fd);
  wait_ready(fd);  // the subscriber exists before the publisher announces itself
  StepResult r;
  const int count = count_override > 0 ? count_override : std::max(10, static_cast<int>(rate_hz * seconds));
  if (mode == "rgbdflow") {
    rdds::DdsExtension ext;
    ExtensionContext ctx;
    ctx.graph_name = "dds_bench";
    ctx.options = {{"domain", std::to_string(domain)},
                   {"transport", g_transport},
                   {"telemetry", "off"},
                   {"wait_for_subscribers", "1"},
                   {"wait_timeout_s", "20"}};
    rdds::PublishRequest rq;
    rq.node = "camera";
    rq.port = "frame";
    rq.type = "RgbdFrame";
    rq.topic = topic;  // plugin defaults for frames: best_effort, depth 2, queue 4, async
    if (reliable)
      rq.options = {{"reliability", "reliable"},
                    {"history", "keep_all"},
                    {"depth", "8"},
                    {"queue", std::to_string(count)}};
    ext.configure(ctx, {rq});  // returns once the writer matched the subscriber
    std::this_thread::sleep_for(std::chrono::milliseconds(250));  // reader side matched too (as raw)
    auto tap = ext.tap(rq);
    auto shared = std::make_shared<const RgbdFrame>(frame);
    const double cpu0 = process_cpu_s();
    const double faults0 = process_faults();
    r.achieved_hz = pace(count, rate_hz, [&](int i) {
      Header h;
      h.seq = static_cast<std::uint64_t>(i + 1);
      h.stamp_ns = rdds::realtime_ns();  // emission time
      tap->on_packet(make_packet<RgbdFrame>(h, shared));
    });
    ext.on_stop();  // drains the queue: every frame's conversion and write is counted
    r.pub_cpu_ms = 1e3 * (process_cpu_s() - cpu0) / count;
    r.pub_faults = (process_faults() - faults0) / count;
    r.dropped_queue = ext.stats().at(0).dropped_queue_full;
  } else {
    rdds::DdsOptions o;
    o.domain = domain;
    o.transport = g_transport;
    auto participant = rdds::make_participant(o, "raw_pub");
    fdds::TypeSupport type(new msgs::RgbdImagePubSubType());
    type.register_type(participant.get());
    auto* t = participant->create_topic(topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
    qos.reliability().kind = reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
    qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 200000000);
    // Fast DDS 2.x defaults a DataWriter to TRANSIENT_LOCAL (readers to VOLATILE); the
    // plugin's writers are VOLATILE unless `durability: transient_local`: the same here.
    qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    qos.history().depth = 2;
    if (reliable) {
      qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
      qos.resource_limits().max_samples = 8;
      qos.resource_limits().max_samples_per_instance = 8;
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
    const double cpu0 = process_cpu_s();
    const double faults0 = process_faults();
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
    r.pub_cpu_ms = 1e3 * (process_cpu_s() - cpu0) / count;
    r.pub_faults = (process_faults() - faults0) / count;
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
    std::sscanf(out.c_str() + pos,
                "result received=%llu p50_ms=%lf p99_ms=%lf span_s=%lf cpu_ms=%lf faults=%lf", &rec,
                &r.p50_ms, &r.p99_ms, &r.span_s, &r.sub_cpu_ms, &r.sub_faults);
    r.received = rec;
  }
  return r;
}

// ---- (de)serialisation path without transport ------------------------------------------------

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

/// Thread CPU per call of `f` [ms], `n` calls after 5 warm-up calls.
template <class F>
double per_call_ms(int n, F f) {
  for (int i = 0; i < 5; ++i) f();
  const double t0 = thread_cpu_ms();
  for (int i = 0; i < n; ++i) f();
  return (thread_cpu_ms() - t0) / n;
}

/// What each path does per frame around the transport, on this thread: the raw peer
/// serialises / deserialises one reused fastddsgen sample; rgbdflow converts the
/// RgbdFrame (publisher) and rebuilds one (subscriber), through the IDL sample (the
/// previous path) or the direct type (now). Payload buffers are reused, like the
/// DataWriter's and DataReader's pools.
void serialisation_cost(const RgbdFrame& frame, int n) {
  using eprosima::fastrtps::rtps::SerializedPayload_t;
  const rdds::Converter* c = rdds::TypeTable::instance().find_payload("RgbdFrame");
  const Packet packet = make_packet<RgbdFrame>(Header{}, std::make_shared<const RgbdFrame>(frame));
  const rdds::ConvertOptions opts;
  msgs::RgbdImagePubSubType gen;
  rdds::DirectRgbdImagePubSubType dir;
  msgs::RgbdImage raw_sample;
  rdds::encode_image(frame.color, "raw", 90, raw_sample.color());
  rdds::encode_image(frame.depth, "raw", 90, raw_sample.depth());
  SerializedPayload_t payload(gen.getSerializedSizeProvider(&raw_sample)() + 64);
  std::printf("\n(de)serialisation path per frame, no transport (thread CPU, %d frames, buffers reused):\n",
              n);
  const double w_raw = per_call_ms(n, [&] { gen.serialize(&raw_sample, &payload); });
  const double w_idl = per_call_ms(n, [&] {
    auto s = c->to_idl(packet, opts);
    gen.serialize(s.get(), &payload);
  });
  const double w_dir = per_call_ms(n, [&] {
    auto s = c->direct->to_sample(packet, opts);
    dir.serialize(s.get(), &payload);
  });
  gen.serialize(&raw_sample, &payload);
  msgs::RgbdImage in;
  auto in_dir = c->direct->create();
  const double r_raw = per_call_ms(n, [&] { gen.deserialize(&payload, &in); });
  const double r_idl = per_call_ms(n, [&] {
    gen.deserialize(&payload, &in);
    (void)c->from_idl(&in);
  });
  const double r_dir = per_call_ms(n, [&] {
    dir.deserialize(&payload, in_dir.get());
    (void)c->direct->from_sample(in_dir.get());
  });
  std::printf(
      "  write: raw sample -> CDR %.3f ms | rgbdflow via IDL sample %.3f ms | rgbdflow direct %.3f ms\n",
      w_raw, w_idl, w_dir);
  std::printf(
      "  read:  CDR -> raw sample %.3f ms | rgbdflow via IDL sample %.3f ms | rgbdflow direct %.3f ms\n",
      r_raw, r_idl, r_dir);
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
  rdds::PublishRequest rq;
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
  if (argc >= 7 && std::strcmp(argv[1], "--sub") == 0) g_transport = argv[6];
  if (argc >= 5 && std::strcmp(argv[1], "--sub") == 0)
    return run_subscriber(argv[2], std::atoi(argv[3]), argv[4],
                          argc > 5 && std::strcmp(argv[5], "reliable") == 0);
  if (argc >= 3 && std::strcmp(argv[1], "--telemetry-sub") == 0) return run_telemetry_sub(std::atoi(argv[2]));
  double seconds = 1.5;
  std::vector<double> rates = {15, 30, 45, 60, 90, 120, 240};
  int domain = 150 + static_cast<int>(getpid() % 50);
  int reliable_frames = 150;  // 0: skip the reliable section
  bool telemetry = true;
  int repeat = 1;  // raw/rgbdflow pairs per rate (and per reliable section)
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--seconds") seconds = std::atof(argv[i + 1]);
    if (k == "--domain") domain = std::atoi(argv[i + 1]);
    if (k == "--transport") g_transport = argv[i + 1];
    if (k == "--reliable-frames") reliable_frames = std::atoi(argv[i + 1]);
    if (k == "--sub") g_sub_mode = argv[i + 1];
    if (k == "--repeat") repeat = std::max(1, std::atoi(argv[i + 1]));
    if (k == "--telemetry") telemetry = std::strcmp(argv[i + 1], "off") != 0;
    if (k == "--rates") {
      rates.clear();
      for (char* tok = std::strtok(argv[i + 1], ","); tok; tok = std::strtok(nullptr, ","))
        rates.push_back(std::atof(tok));
    }
  }
  const RgbdFrame frame = make_frame();
  std::printf(
      "dds_bench: 640x480 RGB-D (BGR8 + float depth, %.2f MB) to a subscriber process, %.1f s per step,\n"
      "domain %d, transport %s, best_effort KEEP_LAST 2, async (both paths)\n"
      "cpu = CPU time per frame (user + system, every thread of the process) of publisher / subscriber\n\n",
      (kW * kH * 3 + kW * kH * 4) / 1e6, seconds, domain, g_transport.c_str());
  std::printf("%6s | %-51s | %-57s\n", "rate", "raw Fast DDS",
              "rgbdflow (tap->queue->writer->DataWriter; reader->RgbdFrame)");
  std::printf("%6s | %7s %8s %6s %7s %9s | %7s %8s %6s %7s %9s %5s\n", "Hz", "recv", "achieved", "p50ms",
              "p99ms", "cpu pub/sub", "recv", "achieved", "p50ms", "p99ms", "cpu pub/sub", "qdrop");
  StepResult last_raw, last_rgbd;
  double best_raw = 0, best_rgbd = 0;
  double top_raw = 0, top_rgbd = 0;  // delivered frames per second, best step
  double p50_raw = 0, p99_raw = 0, p50_rgbd = 0, p99_rgbd = 0;
  // Per pair at the highest offered rate (saturation): delivered frames/s of each path.
  std::vector<double> sat_raw, sat_rgbd, sat_ratio, sat_cpu_pub_raw, sat_cpu_pub_rgbd, sat_cpu_sub_raw,
      sat_cpu_sub_rgbd;
  for (double rate : rates) {
    for (int rep = 0; rep < repeat; ++rep) {
      // raw and rgbdflow alternate (ABBA order over repeats): the same load for both.
      StepResult raw, rgbd;
      if (rep % 2 == 0) {
        raw = run_step("raw", domain, rate, seconds, frame);
        rgbd = run_step("rgbdflow", domain, rate, seconds, frame);
      } else {
        rgbd = run_step("rgbdflow", domain, rate, seconds, frame);
        raw = run_step("raw", domain, rate, seconds, frame);
      }
      std::printf(
          "%6.0f | %3llu/%-3llu %8.1f %6.2f %7.2f %4.2f/%4.2f | %3llu/%-3llu %8.1f %6.2f %7.2f %4.2f/%4.2f "
          "%5llu\n",
          rate, static_cast<unsigned long long>(raw.received), static_cast<unsigned long long>(raw.sent),
          raw.achieved_hz, raw.p50_ms, raw.p99_ms, raw.pub_cpu_ms, raw.sub_cpu_ms,
          static_cast<unsigned long long>(rgbd.received), static_cast<unsigned long long>(rgbd.sent),
          rgbd.achieved_hz, rgbd.p50_ms, rgbd.p99_ms, rgbd.pub_cpu_ms, rgbd.sub_cpu_ms,
          static_cast<unsigned long long>(rgbd.dropped_queue));
      std::fflush(stdout);
      if (rate == rates.back()) {
        sat_raw.push_back(static_cast<double>(raw.received) / seconds);
        sat_rgbd.push_back(static_cast<double>(rgbd.received) / seconds);
        sat_ratio.push_back(raw.received > 0 ? static_cast<double>(rgbd.received) / raw.received : 0.0);
        sat_cpu_pub_raw.push_back(raw.pub_cpu_ms);
        sat_cpu_pub_rgbd.push_back(rgbd.pub_cpu_ms);
        sat_cpu_sub_raw.push_back(raw.sub_cpu_ms);
        sat_cpu_sub_rgbd.push_back(rgbd.sub_cpu_ms);
        last_raw = raw;
        last_rgbd = rgbd;
      }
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
  }
  auto med = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  auto lo = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
  };
  auto hi = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
  };
  std::printf(
      "\nhighest rate with a lossless step: raw %.0f Hz, rgbdflow %.0f Hz, ratio %.2fx (target >= 0.9x)\n",
      best_raw, best_rgbd, best_raw > 0 ? best_rgbd / best_raw : 0.0);
  std::printf("latency at that rate: raw p50 %.2f / p99 %.2f ms, rgbdflow p50 %.2f / p99 %.2f ms\n", p50_raw,
              p99_raw, p50_rgbd, p99_rgbd);
  std::printf("highest delivered rate of any step: raw %.1f Hz, rgbdflow %.1f Hz, ratio %.2fx\n", top_raw,
              top_rgbd, top_raw > 0 ? top_rgbd / top_raw : 0.0);
  std::printf(
      "saturation (%.0f Hz offered, %zu pairs): delivered raw %.1f Hz (%.1f-%.1f), rgbdflow %.1f Hz "
      "(%.1f-%.1f); ratio per pair median %.2fx (%.2f-%.2f) (target >= 0.9x)\n",
      rates.empty() ? 0.0 : rates.back(), sat_ratio.size(), med(sat_raw), lo(sat_raw), hi(sat_raw),
      med(sat_rgbd), lo(sat_rgbd), hi(sat_rgbd), med(sat_ratio), lo(sat_ratio), hi(sat_ratio));
  std::printf(
      "CPU per frame at saturation (median): publisher raw %.3f ms, rgbdflow %.3f ms; subscriber raw %.3f "
      "ms, "
      "rgbdflow %.3f ms\n",
      med(sat_cpu_pub_raw), med(sat_cpu_pub_rgbd), med(sat_cpu_sub_raw), med(sat_cpu_sub_rgbd));
  std::printf(
      "minor page faults per frame (last pair): publisher raw %.1f, rgbdflow %.1f; subscriber raw %.1f, "
      "rgbdflow %.1f\n",
      last_raw.pub_faults, last_rgbd.pub_faults, last_raw.sub_faults, last_rgbd.sub_faults);

  serialisation_cost(frame, 200);
  if (reliable_frames <= 0) {
    if (telemetry) telemetry_cost(domain);
    return 0;
  }

  // Lossless throughput: reliable, KEEP_ALL (8 samples), 150 frames as fast as possible.
  std::printf("\nreliable lossless throughput (%d frames as fast as possible, RELIABLE + KEEP_ALL 8):\n",
              reliable_frames);
  std::vector<double> rel_ratio;
  for (int rep = 0; rep < repeat; ++rep) {
    double hz_raw = 0, hz_rgbd = 0;
    const std::vector<const char*> order = rep % 2 == 0 ? std::vector<const char*>{"raw", "rgbdflow"}
                                                        : std::vector<const char*>{"rgbdflow", "raw"};
    for (const char* mode : order) {
      const StepResult r = run_step(mode, domain, 0, 0, frame, true, reliable_frames);
      const double hz = r.span_s > 0 ? static_cast<double>(r.received - 1) / r.span_s : 0.0;
      std::printf(
          "  %-9s received %llu/%llu, %.1f frames/s, latency p50 %.2f / p99 %.2f ms, cpu pub %.3f / sub %.3f "
          "ms\n",
          mode, static_cast<unsigned long long>(r.received), static_cast<unsigned long long>(r.sent), hz,
          r.p50_ms, r.p99_ms, r.pub_cpu_ms, r.sub_cpu_ms);
      (std::string(mode) == "raw" ? hz_raw : hz_rgbd) = hz;
    }
    rel_ratio.push_back(hz_raw > 0 ? hz_rgbd / hz_raw : 0.0);
  }
  std::printf("  ratio rgbdflow / raw per pair: median %.2fx (%.2f-%.2f, %zu pairs) (target >= 0.9x)\n",
              med(rel_ratio), lo(rel_ratio), hi(rel_ratio), rel_ratio.size());
  if (telemetry) telemetry_cost(domain);
  return 0;
}
