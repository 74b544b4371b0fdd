// dds_subscribe: a source that emits the samples of one DDS topic as rgbdflow
// messages, so one pipeline can span processes and machines.
//
// Inputs:  none (source).
// Outputs: one port per subscribable payload type; only the one named by `type` emits:
//   frame (RgbdFrame, from rgbdflow::msgs::RgbdImage), pose (PoseStamped),
//   relative_pose (RelativePose), cloud (PointCloud), mesh (TriangleMesh), report (Report),
//   image (Image).
//   Messages keep the publisher's header (seq, stamp, frame id).
// Params:
//   topic       (string, required)  DDS topic, e.g. rgbdflow/camera/frame
//   type        (string, RgbdFrame) payload type of the topic
//   domain      (int, -1)           DDS domain id; -1: $RGBDFLOW_DDS_DOMAIN or 0
//   transport   (string, loopback)  loopback | shm | udp | default | profile
//   profile     (string, "")        Fast DDS XML profile file
//   naming      (string, rgbdflow)  rgbdflow | ros2 (topic rt/<topic>, type rgbdflow_msgs::msg::dds_::<T>_)
//   reliability (string, reliable)  reliable | best_effort (must be compatible with the writer)
//   depth       (int, 16)           reader KEEP_LAST history depth [samples]
//   durability  (string, volatile)  volatile | transient_local
//   timeout_s   (double, 0)         finish when no sample arrived for this long; 0 = never [s]
//   poll_s      (double, 0.02)      longest wait for a sample inside one process() step [s]
// Finishes on the publisher's end-of-stream marker (header.end_of_stream), when every
// matched writer is gone (publisher crashed or stopped), on timeout_s, or on stop.
// Threading: Fast DDS's own threads receive; process() takes one sample, waiting at
// most poll_s, so a worker is never held longer than that.
//
//   fusion_in:
//     type: dds_subscribe
//     params: { topic: rgbdflow/camera/frame, type: RgbdFrame, timeout_s: 10 }
//   fuse:
//     inputs: { frame: fusion_in.frame }
#include <chrono>
#include <functional>
#include <map>

#include "rgbdflow/dds/dds.hpp"
#include "rgbdflow/graph/node.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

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
    s.doc(
         "Emits the samples of a DDS topic (published by another rgbdflow graph or any DDS "
         "application with the rgbdflow IDL) as messages with their original header.")
        .traits(kSource);
    s.output(kFrame).output(kPose).output(kRelative).output(kCloud).output(kMesh).output(kReport).output(
        kImage);
    s.required_param("topic", ParamType::kString, "DDS topic name");
    s.param("type", "RgbdFrame", "payload type of the topic")
        .choices(
            {"RgbdFrame", "PoseStamped", "RelativePose", "PointCloud", "TriangleMesh", "Report", "Image"});
    s.param("domain", -1, "DDS domain id; -1: $RGBDFLOW_DDS_DOMAIN or 0").range(-1, 232);
    s.param("transport", "loopback", "DDS transport")
        .choices({"loopback", "shm", "udp", "default", "profile"});
    s.param("profile", "", "Fast DDS XML profile file");
    s.param("naming", "rgbdflow", "names on the wire: rgbdflow, or ros2 (rt/ topic prefix, ROS 2 type names)")
        .choices({"rgbdflow", "ros2"});
    s.param("reliability", "reliable", "reader reliability").choices({"reliable", "best_effort"});
    s.param("depth", 16, "reader history depth").range(1, 100000);
    s.param("durability", "volatile", "reader durability").choices({"volatile", "transient_local"});
    s.param("timeout_s", 0.0, "finish after this long without a sample (0 = never)").min(0).unit("s");
    s.param("poll_s", 0.02, "longest wait inside one step").range(0, 1).unit("s");
    s.check([](const NodeConfig& c, ParamErrors& e) {
      const Params& p = c.params;
      const auto topic = p.get<std::string>("topic");
      if (std::string why = dds::check_topic_name(topic, true); !why.empty())
        e.error("topic", "invalid DDS topic name '" + topic + "': " + why);
    });
  }

  explicit DdsSubscribe(const NodeConfig& c)
      : timeout_s_(c.params.get<double>("timeout_s")), poll_s_(c.params.get<double>("poll_s")) {
    const auto type = c.params.get<std::string>("type");
    std::map<std::string, std::string> o{{"transport", c.params.get<std::string>("transport")}};
    if (const auto d = c.params.get<std::int64_t>("domain"); d >= 0) o["domain"] = std::to_string(d);
    if (const auto p = c.params.get<std::string>("profile"); !p.empty()) o["profile"] = p;
    o["naming"] = c.params.get<std::string>("naming");
    dds::ReaderSettings rs;
    rs.reliable = c.params.get<std::string>("reliability") == "reliable";
    rs.depth = static_cast<int>(c.params.get<std::int64_t>("depth"));
    rs.transient_local = c.params.get<std::string>("durability") == "transient_local";
    reader_ = std::make_unique<dds::PacketReader>(dds::DdsOptions::from_map(o),
                                                  c.params.get<std::string>("topic"), type, rs);
    emit_ = emitter(type);
    last_sample_ = std::chrono::steady_clock::now();
  }

  void process(Context& ctx) override {
    if (ctx.stop_requested() || reader_->end_of_stream() || reader_->writer_lost()) {
      // Samples that arrived before the marker / loss are still delivered first.
      if (auto p = reader_->take(0.0)) return emit_(ctx, *p);
      return ctx.finish();
    }
    if (auto p = reader_->take(poll_s_)) {
      last_sample_ = std::chrono::steady_clock::now();
      return emit_(ctx, *p);
    }
    if (timeout_s_ > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_sample_).count() > timeout_s_)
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

  std::unique_ptr<dds::PacketReader> reader_;
  Emit emit_;
  double timeout_s_;
  double poll_s_;
  std::chrono::steady_clock::time_point last_sample_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::DdsSubscribe, "dds_subscribe")
