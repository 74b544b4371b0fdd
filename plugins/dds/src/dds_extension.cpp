// The `dds` extension: owns the `publish:` node key, validates every publish request at
// load time, creates one TopicWriter per request plus the telemetry writer, taps ports
// without waiting.
#include "rgbdflow/dds/extension.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <thread>

#include "participant.hpp"
#include "rgbdflow/graph/log.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/dds/dds.hpp"
#include "rgbdflow_msgs/Telemetry.h"
#include "telemetry.hpp"
#include "topic_writer.hpp"

namespace rgbdflow::dds {

namespace {

std::int64_t thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

bool parse_int(const std::string& s, long min, long max, long& out) {
  try {
    std::size_t used = 0;
    out = std::stol(s, &used);
    return used == s.size() && out >= min && out <= max;
  } catch (const std::exception&) {
    return false;
  }
}

bool parse_double(const std::string& s, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(s, &used);
    return used == s.size() && out >= 0;
  } catch (const std::exception&) {
    return false;
  }
}

SourceLoc loc_of(const std::map<std::string, SourceLoc>& locs, const std::string& key,
                 const SourceLoc& fallback) {
  auto it = locs.find(key);
  return it == locs.end() || it->second.line == 0 ? fallback : it->second;
}

const std::string* opt(const std::map<std::string, std::string>& m, const char* key) {
  auto it = m.find(key);
  return it == m.end() ? nullptr : &it->second;
}

constexpr const char* kTopicOptions[] = {"reliability",    "depth",        "history",
                                         "durability",     "queue",        "encoding",
                                         "depth_encoding", "jpeg_quality", "publish_mode"};

bool is_topic_option(const std::string& key) {
  return std::find_if(std::begin(kTopicOptions), std::end(kTopicOptions),
                      [&](const char* k) { return key == k; }) != std::end(kTopicOptions);
}

/// Holds its writer: a tap the executor keeps a little longer than the extension stays valid.
class Tap : public PortTap {
 public:
  explicit Tap(std::shared_ptr<TopicWriter> w) : writer_(std::move(w)) {}
  void on_packet(const Packet& packet) override { writer_->offer(packet); }

 private:
  std::shared_ptr<TopicWriter> writer_;
};

}  // namespace

struct DdsExtension::Impl {
  ExtensionContext ctx;
  DdsOptions options;
  ParticipantPtr participant;
  struct Entry {
    PublishRequest request;
    WriterSettings settings;
    std::shared_ptr<TopicWriter> writer;
  };
  std::vector<Entry> entries;
  std::unique_ptr<TopicWriter> telemetry;
  TelemetryIdentity identity;
  int wait_for_subscribers = 0;
  bool telemetry_on = true;
  double wait_timeout_s = 10.0;
  double drain_timeout_s = 5.0;
  std::mutex metrics_mutex;
  std::uint64_t telemetry_seq = 0;
  std::int64_t telemetry_cpu_ns = 0;
  MetricsSnapshot last;
  bool stopped = false;

  /// Validates one request into writer settings; appends diagnostics naming the port.
  void check(const PublishRequest& r, std::vector<Diagnostic>& diags, WriterSettings& s) const {
    const std::string where = "node '" + r.node + "' port '" + r.port + "'";
    auto fail = [&](const std::string& msg) { diags.push_back({r.loc, where + ": " + msg}); };
    // An option's problem is reported at its value (the publish entry when not known).
    auto fail_at = [&](const std::string& key, const std::string& msg) {
      diags.push_back({loc_of(r.option_locs, key, r.loc), where + ": " + msg});
    };
    if (std::string why = check_topic_name(r.topic); !why.empty())
      fail("invalid DDS topic name '" + r.topic + "': " + why);
    const Converter* c = TypeTable::instance().find_payload(r.type);
    if (c == nullptr) {
      fail("payload type '" + r.type +
           "' has no DDS IDL type; publishable types: " + join(publishable_payloads()));
      return;
    }
    s.topic = r.topic;
    s.converter = c;
    s.idl = c->idl;
    s.reliable = !c->idl->large;
    s.async = c->idl->large;
    s.depth = c->idl->large ? 2 : 16;
    s.queue = c->idl->large ? 4 : 32;
    for (const auto& [key, value] : r.options) {
      if (!is_topic_option(key))
        fail_at(key, "unknown publish option '" + key +
                         "' (known: reliability, depth, history, durability, queue, "
                         "encoding, depth_encoding, jpeg_quality, publish_mode)");
    }
    if (const auto* v = opt(r.options, "reliability")) {
      if (*v == "reliable")
        s.reliable = true;
      else if (*v == "best_effort")
        s.reliable = false;
      else if (*v == "auto")
        s.reliable = !c->idl->large;
      else
        fail_at("reliability", "option 'reliability': expected reliable or best_effort, got '" + *v + "'");
    }
    long n = 0;
    if (const auto* v = opt(r.options, "depth")) {
      if (parse_int(*v, 1, 100000, n))
        s.depth = static_cast<int>(n);
      else
        fail_at("depth", "option 'depth': expected an integer in [1, 100000], got '" + *v + "'");
    }
    if (const auto* v = opt(r.options, "queue")) {
      if (parse_int(*v, 1, 100000, n))
        s.queue = static_cast<std::size_t>(n);
      else
        fail_at("queue", "option 'queue': expected an integer in [1, 100000], got '" + *v + "'");
    }
    if (const auto* v = opt(r.options, "history")) {
      if (*v == "keep_all")
        s.keep_all = true;
      else if (*v != "keep_last")
        fail_at("history", "option 'history': expected keep_last or keep_all, got '" + *v + "'");
    }
    if (const auto* v = opt(r.options, "durability")) {
      if (*v == "transient_local")
        s.transient_local = true;
      else if (*v != "volatile")
        fail_at("durability", "option 'durability': expected volatile or transient_local, got '" + *v + "'");
    }
    if (const auto* v = opt(r.options, "publish_mode")) {
      if (*v == "async")
        s.async = true;
      else if (*v == "sync")
        s.async = false;
      else
        fail_at("publish_mode", "option 'publish_mode': expected sync or async, got '" + *v + "'");
    }
    if (const auto* v = opt(r.options, "encoding")) {
      if (std::find(c->encodings.begin(), c->encodings.end(), *v) == c->encodings.end())
        fail_at("encoding",
                "option 'encoding': " +
                    (c->encodings.empty() ? "payload type '" + r.type + "' takes no encoding"
                                          : "expected one of " + join(c->encodings) + ", got '" + *v + "'"));
      else
        s.convert.encoding = *v;
    }
    if (const auto* v = opt(r.options, "depth_encoding")) {
      if (*v != "32FC1" && *v != "16UC1" && *v != "png")
        fail_at("depth_encoding", "option 'depth_encoding': expected 32FC1, 16UC1 or png, got '" + *v + "'");
      else
        s.convert.depth_encoding = *v == "32FC1" ? "raw" : *v;
    }
    if (const auto* v = opt(r.options, "jpeg_quality")) {
      if (parse_int(*v, 0, 100, n))
        s.convert.jpeg_quality = static_cast<int>(n);
      else
        fail_at("jpeg_quality", "option 'jpeg_quality': expected an integer in [0, 100], got '" + *v + "'");
    }
  }

  std::vector<TopicStats> topic_stats() const {
    std::vector<TopicStats> out;
    for (const auto& e : entries)
      if (e.writer) out.push_back(e.writer->stats());
    return out;
  }

  void publish_telemetry(const MetricsSnapshot& snapshot, bool eos) {
    if (!telemetry) return;
    const std::int64_t t0 = thread_cpu_ns();
    auto sample = std::make_shared<msgs::Telemetry>();
    to_telemetry(snapshot, topic_stats(), identity, *sample);
    sample->header().seq(++telemetry_seq);
    sample->header().stamp_ns(realtime_ns());
    sample->header().frame_id(snapshot.graph);
    sample->header().end_of_stream(eos);
    telemetry->offer_sample(std::move(sample));
    telemetry_cpu_ns += thread_cpu_ns() - t0;
  }
};

DdsExtension::DdsExtension() : impl_(std::make_unique<Impl>()) {}

std::vector<NodeKey> DdsExtension::node_keys() {
  return {{"publish", R"json({
    "description": "a mapping from output port to DDS topic",
    "type": ["object", "null"],
    "additionalProperties": {
      "description": "a DDS topic name, or { topic: t, reliability: reliable|best_effort|auto, depth: N, encoding: e, ... } (options are checked by the extension)",
      "oneOf": [
        { "type": "string", "minLength": 1 },
        {
          "type": "object",
          "required": ["topic"],
          "properties": {
            "topic": { "type": "string", "minLength": 1 },
            "reliability": { "type": "string", "enum": ["reliable", "best_effort", "auto"] },
            "depth": { "type": "integer", "minimum": 1 }
          },
          "additionalProperties": {
            "description": "a scalar (string, number or boolean)",
            "type": ["string", "number", "integer", "boolean"]
          }
        }
      ]
    }
  })json"}};
}

std::vector<PublishRequest> DdsExtension::publish_requests(const ExtensionContext& ctx,
                                                           std::vector<Diagnostic>& diags) {
  std::vector<PublishRequest> out;
  for (const NodeSection& section : ctx.sections) {
    if (section.key != "publish") continue;
    const auto& outputs = section.spec->outputs();
    for (const auto& [port, value] : section.value.items) {
      const PortSpec* spec = section.spec->find_output(port);
      if (spec == nullptr) {
        std::vector<std::string> names;
        std::string list;
        for (const auto& o : outputs) {
          names.push_back(o.name);
          list += (list.empty() ? "" : ", ") + o.name + " (" + o.type + ")";
        }
        const std::string best = closest_match(port, names);
        diags.push_back({value.key_loc,
                         "node '" + section.node + "' (type " + section.type + ") cannot publish '" + port +
                             "': no such output" + (best.empty() ? "" : " (did you mean '" + best + "'?)") +
                             (outputs.empty() ? "; it has no outputs" : "; outputs: " + list)});
        continue;
      }
      PublishRequest r{section.node, port, spec->type, value.text, {}, value.key_loc, {}};
      for (const auto& [key, option] : value.items) {
        if (key == "topic") {
          r.topic = option.text;
        } else {
          r.options[key] = option.text;
          r.option_locs[key] = option.loc;
        }
      }
      out.push_back(std::move(r));
    }
  }
  return out;
}

void DdsExtension::check(const ExtensionContext& ctx) {
  std::vector<Diagnostic> diags;
  const auto requests = publish_requests(ctx, diags);
  try {
    check(ctx, requests);
  } catch (const GraphError& e) {
    diags.insert(diags.end(), e.diagnostics().begin(), e.diagnostics().end());
  }
  std::stable_sort(diags.begin(), diags.end(), [](const Diagnostic& a, const Diagnostic& b) {
    return std::make_pair(a.loc.line, a.loc.col) < std::make_pair(b.loc.line, b.loc.col);
  });
  if (!diags.empty()) throw GraphError(std::move(diags));
}

void DdsExtension::configure(const ExtensionContext& ctx) {
  check(ctx);
  std::vector<Diagnostic> unused;
  configure(ctx, publish_requests(ctx, unused));
}

std::vector<PortTapRequest> DdsExtension::taps() {
  std::vector<PortTapRequest> out;
  for (const auto& e : impl_->entries)
    out.push_back({e.request.node, e.request.port, std::make_shared<Tap>(e.writer), e.request.loc});
  return out;
}

DdsExtension::~DdsExtension() { on_stop(); }

void DdsExtension::check(const ExtensionContext& ctx, const std::vector<PublishRequest>& publish) {
  Impl& m = *impl_;
  m.ctx = ctx;
  std::vector<Diagnostic> diags;
  const std::string where = "extension 'dds'";
  try {
    m.options = DdsOptions::from_map(ctx.options);
  } catch (const std::invalid_argument& e) {
    diags.push_back({ctx.loc, where + ": " + e.what()});
  }
  bool telemetry_on = true;
  for (const auto& [key, value] : ctx.options) {
    double d = 0;
    long n = 0;
    if (key == "domain" || key == "transport" || key == "profile" || key == "profile_name" ||
        key == "intraprocess" || key == "naming") {
      continue;
    } else if (is_topic_option(key)) {
      continue;  // a default for every topic, merged below
    } else if (key == "telemetry") {
      if (value == "on" || value == "true")
        telemetry_on = true;
      else if (value == "off" || value == "false")
        telemetry_on = false;
      else
        diags.push_back({loc_of(ctx.option_locs, key, ctx.loc),
                         where + ": option 'telemetry': expected on or off, got '" + value + "'"});
    } else if (key == "wait_for_subscribers") {
      if (parse_int(value, 0, 1000, n))
        m.wait_for_subscribers = static_cast<int>(n);
      else
        diags.push_back({loc_of(ctx.option_locs, key, ctx.loc),
                         where + ": option 'wait_for_subscribers': expected an integer >= 0"});
    } else if (key == "wait_timeout_s" || key == "drain_timeout_s") {
      if (!parse_double(value, d))
        diags.push_back(
            {loc_of(ctx.option_locs, key, ctx.loc), where + ": option '" + key + "': expected seconds >= 0"});
      else
        (key == "wait_timeout_s" ? m.wait_timeout_s : m.drain_timeout_s) = d;
    } else {
      diags.push_back({loc_of(ctx.option_locs, key, ctx.loc),
                       where + ": unknown option '" + key +
                           "' (known: domain, transport, profile, profile_name, intraprocess, naming, "
                           "telemetry, wait_for_subscribers, wait_timeout_s, drain_timeout_s)"});
    }
  }
  m.entries.clear();
  for (PublishRequest r : publish) {
    const Converter* conv = TypeTable::instance().find_payload(r.type);
    const bool images = conv != nullptr && !conv->encodings.empty();
    for (const auto& [key, value] : ctx.options) {
      const bool image_key = key == "encoding" || key == "depth_encoding" || key == "jpeg_quality";
      if (is_topic_option(key) && (images || !image_key) && r.options.emplace(key, value).second)
        r.option_locs[key] = loc_of(ctx.option_locs, key, ctx.loc);  // the topic's own wins
    }
    Impl::Entry e;
    e.request = r;
    m.check(r, diags, e.settings);
    for (const auto& other : m.entries) {
      if (other.request.topic == r.topic)
        diags.push_back({r.loc, "node '" + r.node + "' port '" + r.port + "': topic '" + r.topic +
                                    "' is already published by node '" + other.request.node + "' port '" +
                                    other.request.port + "'"});
    }
    m.entries.push_back(std::move(e));
  }
  m.telemetry_on = telemetry_on;
  if (!diags.empty()) throw GraphError(std::move(diags));
}

void DdsExtension::configure(const ExtensionContext& ctx, const std::vector<PublishRequest>& publish) {
  check(ctx, publish);
  Impl& m = *impl_;
  const bool telemetry_on = m.telemetry_on;
  const std::string where = "extension 'dds'";
  try {
    m.participant = make_participant(m.options, ctx.graph_name.empty() ? "rgbdflow" : ctx.graph_name);
    for (auto& e : m.entries) {
      e.settings.naming = m.options.naming;
      e.writer = std::make_shared<TopicWriter>(m.participant, e.settings);
    }
    if (telemetry_on) {
      WriterSettings s;
      s.topic = std::string(kTelemetryTopic);
      s.idl = TypeTable::instance().find_idl("rgbdflow::msgs::Telemetry");
      s.reliable = true;
      s.transient_local = true;  // a late monitor (or any reader) gets the last samples at once
      s.naming = m.options.naming;
      s.depth = 4;
      s.queue = 2;
      m.telemetry = std::make_unique<TopicWriter>(m.participant, s);
    }
  } catch (const std::exception& e) {
    throw GraphError({{ctx.loc, where + ": " + e.what()}});
  }
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  m.identity = {ctx.graph_file, host, static_cast<int>(getpid())};
  if (m.wait_for_subscribers > 0) {
    if (!wait_for_subscribers(m.wait_for_subscribers, m.wait_timeout_s))
      print_warning("warning: dds: not every topic has " + std::to_string(m.wait_for_subscribers) +
                    " subscriber(s) after " + std::to_string(m.wait_timeout_s) + " s; publishing anyway");
    // The writer saw the reader; give the reader a moment to see the writer too, or
    // the first samples wait for a heartbeat (~3 s) to be repaired.
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
}

std::shared_ptr<PortTap> DdsExtension::tap(const PublishRequest& request) {
  for (auto& e : impl_->entries) {
    if (e.request.node == request.node && e.request.port == request.port && e.request.topic == request.topic)
      return std::make_shared<Tap>(e.writer);
  }
  throw GraphError({{request.loc, "node '" + request.node + "' port '" + request.port +
                                      "': publish request was not configured"}});
}

void DdsExtension::on_metrics(const MetricsSnapshot& snapshot) {
  std::lock_guard<std::mutex> lock(impl_->metrics_mutex);
  if (impl_->stopped) return;
  impl_->last = snapshot;
  impl_->publish_telemetry(snapshot, false);
}

void DdsExtension::on_stop() {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lock(m.metrics_mutex);
    if (m.stopped) return;
    m.stopped = true;
  }
  for (auto& e : m.entries)
    if (e.writer) e.writer->close(true, m.drain_timeout_s);
  if (m.telemetry) {
    m.publish_telemetry(m.last, true);
    m.telemetry->close(false, 1.0);
  }
}

std::vector<TopicStats> DdsExtension::stats() const { return impl_->topic_stats(); }

double DdsExtension::telemetry_cpu_s() const {
  std::lock_guard<std::mutex> lock(impl_->metrics_mutex);
  return (impl_->telemetry_cpu_ns * 1e-9) + (impl_->telemetry ? impl_->telemetry->thread_cpu_s() : 0.0);
}

std::uint64_t DdsExtension::telemetry_samples() const {
  return impl_->telemetry ? impl_->telemetry->stats().published : 0;
}

bool DdsExtension::wait_for_subscribers(int n, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (auto& e : impl_->entries) {
    const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (!e.writer || !e.writer->wait_for_subscribers(n, std::max(left, 0.0))) return false;
  }
  return true;
}

}  // namespace rgbdflow::dds
