// tum_rgbd: streams a TUM RGB-D benchmark directory (rgb.txt, depth.txt, optional
// groundtruth.txt; reader in algo/io) as RgbdFrames; also reads kitchen-50 (camera.yaml,
// depth scale 1000). Source, one instance.
//   camera: { type: tum_rgbd, params: { path: "${RGBDFLOW_TEST_DATA:-../shared/data}/kitchen-50" } }
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/io/env.hpp"
#include "rgbdflow/io/playback.hpp"
#include "rgbdflow/io/tum_dataset.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class TumRgbdNode : public Node {
  using O = io::TumOptions;
  using P = io::PlaybackOptions;
  enum class OnError { kStop, kSkip };
  struct NodeOptions {
    std::string path;
    OnError on_error = OnError::kStop;
    std::string frame_id = "camera";
  };

 public:
  static constexpr Output<RgbdFrame> kFrame{"frame", "colour + depth [m] + intrinsics + ground truth"};

  static void describe(NodeSpec& s) {
    s.doc("Reads a TUM RGB-D directory (rgb.txt, depth.txt, groundtruth.txt) as RGB-D frames.")
        .traits(kSource);
    s.output(kFrame);
    s.required_param(&NodeOptions::path, "path", "TUM RGB-D directory (${VAR:-default} expanded)");
    s.param(&O::tolerance_s, "tolerance_s", "colour/depth association window").range(0, 10).unit("s");
    s.param(&O::depth_scale, "depth_scale",
            "raw depth units per metre; 0: camera file's depth_scale, else 5000")
        .min(0);
    s.param(&O::camera_file, "camera_file", "intrinsics YAML; empty: <path>/camera.yaml when present");
    s.param(&O::preset, "preset", "intrinsics preset when there is no camera file")
        .choices({"auto", "fr1", "fr2", "fr3"});
    s.param(&O::depth_max_m, "depth_max_m", "depth farther than this becomes 0 (missing)").min(0).unit("m");
    s.param(&NodeOptions::on_error, "on_error", {{"stop", OnError::kStop}, {"skip", OnError::kSkip}},
            "bad frame or line: stop the run, or skip it with a counted warning");
    s.param(&P::start, "start", "first frame index").min(0);
    s.param(&P::max_frames, "max_frames", "frames to emit, 0 = all").min(0);
    s.param(&NodeOptions::frame_id, "frame_id", "header frame id");
    s.param(&P::rate_hz, "rate_hz",
            "live mode: frames per second of wall time, paced by the colour stamps; 0: as fast as possible")
        .range(0, 1e4)
        .unit("Hz");
    s.param(&P::late, "late", io::late_names(),
            "live mode, a frame the graph is too slow for: wait | skip it");
  }

  explicit TumRgbdNode(const NodeConfig& c) : node_(c.params.bind<NodeOptions>()) {
    io::TumOptions o = c.params.bind<O>();
    o.camera_file = io::expand_env(o.camera_file);
    o.skip_malformed = node_.on_error == OnError::kSkip;
    const io::IoResult open = reader_.open(io::expand_env(node_.path), o);
    if (!open) throw DataError(open.error);
    pending_warnings_ = open.warnings;
    playback_.emplace(c.params.bind<P>(), reader_.size(),
                      [this](std::size_t i) { return reader_.frames()[i].rgb.stamp_s; });
  }

  void process(Context& ctx) override {
    if (!started_) {
      started_ = true;
      ctx.set_total(static_cast<std::int64_t>(playback_->total()));
      for (const auto& w : pending_warnings_) ctx.warn(w);
    }
    if (playback_->done() || ctx.stop_requested()) {
      if (const std::string w = playback_->late_warning(); !w.empty()) ctx.warn(w);
      ctx.finish();
      return;
    }
    if (!playback_->due(reader_.frames()[playback_->next()].rgb.stamp_s)) return;  // polled again
    const std::size_t i = playback_->take();
    ctx.set_total(static_cast<std::int64_t>(playback_->expected()));  // falls with late: skip
    io::TumFrameResult r = reader_.load(i);
    if (!r) {
      if (node_.on_error == OnError::kStop) throw DataError(r.error);
      ctx.warn(r.error + " (frame skipped)");
      return;
    }
    Header h = ctx.header();
    h.seq = i;
    h.stamp_ns = std::llround(r.frame.stamp_s * 1e9);
    h.frame_id = node_.frame_id;
    ctx.emit(kFrame, std::move(r.frame), h);
  }

 private:
  NodeOptions node_;
  io::TumReader reader_;
  std::vector<std::string> pending_warnings_;
  std::optional<io::Playback> playback_;  ///< after the reader is open
  bool started_ = false;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::TumRgbdNode, "tum_rgbd")
