// dds_subscribe: a source emitting the samples of one DDS topic as rgbdflow messages
// with the publisher's headers, so one pipeline can span processes and machines. Only
// the output named by `type` emits. Ends on the publisher's end-of-stream marker, when
// every matched writer is gone, on timeout_s, or on stop; process() waits at most
// poll_s. Parameters: `rgbdflow inspect dds_subscribe`.
//   fusion_in: { type: dds_subscribe, params: { topic: rgbdflow/camera/frame, timeout_s: 10 } }
#include <chrono>
#include <functional>
#include <map>
#include <string>

#include "rgbdflow/dds/dds.hpp"
#include "rgbdflow/graph/node.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

struct DdsSubscribeOptions {
  std::string topic, type = "RgbdFrame", profile;
  std::string transport = "loopback", naming = "rgbdflow";
  std::string reliability = "reliable", durability = "volatile";
  int domain = -1, depth = 16;            ///< depth: reader KEEP_LAST history [samples]
  double timeout_s = 0.0, poll_s = 0.02;  ///< [s]
};

class DdsSubscribe : public Node {
 public:
  static constexpr Output<RgbdFrame> kFrame{"frame", "RGB-D frames (type RgbdFrame)"};
  static constexpr Output<PoseStamped> kPose{"pose", "poses (type PoseStamped)"};
  static constexpr Output<RelativePose> kRelative{"relative_pose", "relative poses (type RelativePose)"};
  static constexpr Output<PointCloud> kCloud{"cloud", "point clouds (type PointCloud)"};
  static constexpr Output<TriangleMesh> kMesh{"mesh", "meshes (type TriangleMesh)"};
  static constexpr Output<Report> kReport{"report", "reports (type Report)"};
  static constexpr Output<Image> kImage{"image", "images (type Image)"};

  static void describe(NodeSpec& s) {
    s.doc("Emits the samples of a DDS topic (rgbdflow IDL) as messages with their original headers.")
        .traits(kSource);
    s.output(kFrame).output(kPose).output(kRelative).output(kCloud).output(kMesh);
    s.output(kReport).output(kImage);
    using O = DdsSubscribeOptions;
    s.required_param(&O::topic, "topic", "DDS topic name");
    s.param(&O::type, "type", "payload type of the topic")
        .choices(
            {"RgbdFrame", "PoseStamped", "RelativePose", "PointCloud", "TriangleMesh", "Report", "Image"});
    s.param(&O::domain, "domain", "DDS domain id; -1: $RGBDFLOW_DDS_DOMAIN or 0").range(-1, 232);
    s.param(&O::transport, "transport", "DDS transport")
        .choices({"loopback", "shm", "udp", "default", "profile"});
    s.param(&O::profile, "profile", "Fast DDS XML profile file");
    s.param(&O::naming, "naming", "names on the wire: rgbdflow, or ros2 (rt/ topic prefix, ROS 2 type names)")
        .choices({"rgbdflow", "ros2"});
    s.param(&O::reliability, "reliability", "reader reliability (compatible with the writer's)")
        .choices({"reliable", "best_effort"});
    s.param(&O::depth, "depth", "reader KEEP_LAST history depth [samples]").range(1, 100000);
    s.param(&O::durability, "durability", "reader durability").choices({"volatile", "transient_local"});
    s.param(&O::timeout_s, "timeout_s", "finish after this long without a sample (0 = never)")
        .min(0)
        .unit("s");
    s.param(&O::poll_s, "poll_s", "longest wait inside one step").range(0, 1).unit("s");
    s.check([](const NodeConfig& c, ParamErrors& e) {
      const auto topic = c.params.bind<O>().topic;
      if (std::string why = dds::check_topic_name(topic, true); !why.empty())
        e.error("topic", "invalid DDS topic name '" + topic + "': " + why);
    });
  }

  explicit DdsSubscribe(const NodeConfig& c) : o_(c.params.bind<DdsSubscribeOptions>()) {
    std::map<std::string, std::string> wire{{"transport", o_.transport}, {"naming", o_.naming}};
    if (o_.domain >= 0) wire["domain"] = std::to_string(o_.domain);
    if (!o_.profile.empty()) wire["profile"] = o_.profile;
    dds::ReaderSettings rs;
    rs.reliable = o_.reliability == "reliable";
    rs.depth = o_.depth;
    rs.transient_local = o_.durability == "transient_local";
    reader_ = std::make_unique<dds::PacketReader>(dds::DdsOptions::from_map(wire), o_.topic, o_.type, rs);
    emit_ = emitter(o_.type);
    last_sample_ = std::chrono::steady_clock::now();
  }

  void process(Context& ctx) override {
    if (ctx.stop_requested() || reader_->end_of_stream() || reader_->writer_lost()) {
      // Samples that arrived before the marker / loss are still delivered first.
      if (auto p = reader_->take(0.0)) return emit_(ctx, *p);
      return ctx.finish();
    }
    if (auto p = reader_->take(o_.poll_s)) {
      last_sample_ = std::chrono::steady_clock::now();
      return emit_(ctx, *p);
    }
    if (o_.timeout_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_sample_).count() > o_.timeout_s)
      ctx.finish();
  }

 private:
  using Emit = std::function<void(Context&, const Packet&)>;
  template <class T>
  static Emit emit_on(const Output<T>& port) {
    return [&port](Context& ctx, const Packet& p) { ctx.emit(port, p.as<T>(), p.header()); };
  }
  static Emit emitter(const std::string& type) {
    if (type == "PoseStamped") return emit_on(kPose);
    if (type == "RelativePose") return emit_on(kRelative);
    if (type == "PointCloud") return emit_on(kCloud);
    if (type == "TriangleMesh") return emit_on(kMesh);
    if (type == "Report") return emit_on(kReport);
    if (type == "Image") return emit_on(kImage);
    return emit_on(kFrame);
  }

  DdsSubscribeOptions o_;
  std::unique_ptr<dds::PacketReader> reader_;
  Emit emit_;
  std::chrono::steady_clock::time_point last_sample_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::DdsSubscribe, "dds_subscribe")
