// Runtime extensions: plugins that are not pipeline steps (e.g. the DDS transport).
// They see the graph, may tap any output port, and receive metrics once a second.
// A tap must never block: it is called on a worker thread right after emission.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rgbdflow/graph/error.hpp"
#include "rgbdflow/graph/message.hpp"
#include "rgbdflow/graph/metrics.hpp"

namespace rgbdflow {

/// One `publish:` entry of a node in the YAML: port -> topic with options.
struct PublishRequest {
  std::string node;
  std::string port;
  std::string type;  ///< payload type name of the port
  std::string topic;
  std::map<std::string, std::string> options;  ///< e.g. reliability, depth, encoding
  SourceLoc loc;
  std::map<std::string, SourceLoc> option_locs;  ///< where each option's value is written
};

struct ExtensionContext {
  std::string graph_name;
  std::string graph_file;
  std::map<std::string, std::string> options;  ///< the extension's own YAML section
  SourceLoc loc;
  std::map<std::string, SourceLoc> option_locs;  ///< where each option's value is written
};

class PortTap {
 public:
  virtual ~PortTap() = default;
  virtual void on_packet(const Packet& packet) = 0;  ///< never blocks
};

class Extension {
 public:
  virtual ~Extension() = default;
  /// Load time, before any node is constructed. Throws GraphError naming the place
  /// of every bad request (unknown topic type, invalid topic name...).
  virtual void configure(const ExtensionContext& ctx, const std::vector<PublishRequest>& publish) = 0;
  /// Validation only (`rgbdflow validate`): the same diagnostics as configure(), as a
  /// GraphError, but nothing is created (no participant, socket or file). The default
  /// checks nothing; an extension with options should override it.
  virtual void check(const ExtensionContext& /*ctx*/, const std::vector<PublishRequest>& /*publish*/) {}
  /// One tap per publish request, created after configure().
  virtual std::shared_ptr<PortTap> tap(const PublishRequest& request) = 0;
  virtual void on_metrics(const MetricsSnapshot& /*snapshot*/) {}
  virtual void on_stop() {}
};

using ExtensionFactory = std::function<std::unique_ptr<Extension>()>;

}  // namespace rgbdflow

/// Registers an extension class; place at the end of its .cpp.
#define RGBDFLOW_EXTENSION(ExtClass, ext_name)                                               \
  RGBDFLOW_PLUGIN(rgbdflow_registry_) {                                                      \
    rgbdflow_registry_.add_extension(ext_name, [] { return std::make_unique<ExtClass>(); }); \
  }
