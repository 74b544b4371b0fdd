// The `dds` runtime extension: publishes the ports named under `publish:` (a node key
// it owns: it declares its schema and checks its entries) and the graph's telemetry.
// Registered by plugins/dds/ext_dds.cpp (rgbdflow_ext_dds.so); declared here so tests
// and benchmarks can drive the exact production path.
//
// YAML:
//   extensions:
//     dds: { domain: 0, transport: loopback, profile: qos.xml, telemetry: on,
//            wait_for_subscribers: 0, wait_timeout_s: 10, drain_timeout_s: 5 }
//   nodes:
//     camera:
//       publish:
//         frame: { topic: rgbdflow/camera/frame, reliability: best_effort, depth: 2,
//                  encoding: jpeg, queue: 4 }
//
// Threading: on_packet() only pushes the shared (immutable) packet into the topic's
// bounded queue (oldest dropped and counted when full); one writer thread per topic
// converts and writes. on_metrics() converts the snapshot and queues it likewise.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rgbdflow/graph/extension.hpp"

namespace rgbdflow::dds {

/// One `publish:` entry of a node: port -> topic with options.
struct PublishRequest {
  std::string node;
  std::string port;
  std::string type;  ///< payload type name of the port
  std::string topic;
  std::map<std::string, std::string> options;  ///< e.g. reliability, depth, encoding
  SourceLoc loc;
  std::map<std::string, SourceLoc> option_locs;  ///< where each option's value is written
};

struct TopicStats {
  std::string topic;
  std::string idl_type;
  std::uint64_t offered = 0;    ///< packets handed to the tap
  std::uint64_t published = 0;  ///< samples written
  std::uint64_t dropped_queue_full = 0;
  std::uint64_t errors = 0;  ///< conversion or write failures
  int subscribers = 0;       ///< matched readers now
};

class DdsExtension : public Extension {
 public:
  DdsExtension();
  ~DdsExtension() override;
  /// `publish:`, with its schema.
  static std::vector<NodeKey> node_keys();
  /// The requests of the `publish:` sections of `ctx`; an entry naming no output of
  /// its node is a diagnostic at the entry.
  static std::vector<PublishRequest> publish_requests(const ExtensionContext& ctx,
                                                      std::vector<Diagnostic>& diags);

  void configure(const ExtensionContext& ctx) override;
  void check(const ExtensionContext& ctx) override;
  std::vector<PortTapRequest> taps() override;
  /// The same with the requests given directly (tests, benchmarks).
  void configure(const ExtensionContext& ctx, const std::vector<PublishRequest>& publish);
  /// Options and publish requests only: no participant is created.
  void check(const ExtensionContext& ctx, const std::vector<PublishRequest>& publish);
  std::shared_ptr<PortTap> tap(const PublishRequest& request);
  void on_metrics(const MetricsSnapshot& snapshot) override;
  void on_stop() override;

  [[nodiscard]] std::vector<TopicStats> stats() const;
  /// CPU time spent on telemetry so far (conversion on the caller + writing) [s].
  [[nodiscard]] double telemetry_cpu_s() const;
  [[nodiscard]] std::uint64_t telemetry_samples() const;
  /// Blocks until every topic has at least `n` subscribers; false on timeout.
  bool wait_for_subscribers(int n, double timeout_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rgbdflow::dds
