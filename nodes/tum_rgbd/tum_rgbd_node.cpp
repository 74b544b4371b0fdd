// tum_rgbd: streams a TUM RGB-D benchmark directory (rgb.txt, depth.txt, optional
// groundtruth.txt) as RgbdFrames; also reads kitchen-50 (camera.yaml, depth scale 1000).
//
// Inputs:  none (source)
// Outputs: frame RgbdFrame  colour (BGR), depth CV_32F [m] (0 = none), intrinsics, ground
//                           truth T_world_camera interpolated (slerp) at the colour stamp;
//                           header seq = frame index, stamp = colour timestamp
// Params:  path         string  (required) dataset directory; ${VAR} / ${VAR:-default} expanded
//          tolerance_s  double  0.02   colour/depth association window [s] (associate.py)
//          depth_scale  double  0      raw units per metre; 0: camera file's depth_scale, else 5000
//          camera_file  string  ""     intrinsics YAML; "": <path>/camera.yaml when present
//          preset       string  auto   auto | fr1 | fr2 | fr3 (auto: camera file, else freiburgN in path)
//          depth_max_m  double  10.0   farther depth becomes 0 [m]; raw 0 and 65535 are missing
//          on_error     string  stop   stop: a bad frame or list line fails the run (DataError naming
//                                      file and line); skip: counted warning, the frame is left out
//          start        int     0      first frame index
//          max_frames   int     0      frames to emit (0 = all)
//          frame_id     string  camera header frame id
//          rate_hz      double  0      live mode: frames per second of wall time, paced by the colour
//                                      stamps (speed = rate_hz / the sequence's mean frame rate, so the
//                                      stamps' jitter and gaps are kept); 0 = as fast as possible
// Threading: source, one instance.
//
//   camera:
//     type: tum_rgbd
//     params: { path: "${RGBDFLOW_TEST_DATA:-../shared/data}/kitchen-50", on_error: skip }
//
// Eq. (1) of the enhanced-mapping method (back-projection) is applied downstream with
// the depth_camera intrinsics carried by every frame.
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/io/pacer.hpp"
#include "rgbdflow/io/tum_dataset.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {
namespace {

// "${HOME}/x", "${DATA:-/fallback}/x": environment expansion for dataset paths.
std::string expand_env(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::size_t close = s.find('}', i);
    if (s.compare(i, 2, "${") != 0 || close == std::string::npos) {
      out += s[i];
      continue;
    }
    std::string body = s.substr(i + 2, close - i - 2), fallback;
    if (const auto d = body.find(":-"); d != std::string::npos) {
      fallback = body.substr(d + 2);
      body = body.substr(0, d);
    }
    const char* v = std::getenv(body.c_str());
    out += (v && *v) ? std::string(v) : fallback;
    i = close;
  }
  return out;
}

}  // namespace

class TumRgbdNode : public Node {
 public:
  static constexpr Output<RgbdFrame> kFrame{"frame", "colour + depth [m] + intrinsics + ground truth"};

  static void describe(NodeSpec& s) {
    s.doc("Reads a TUM RGB-D directory (rgb.txt, depth.txt, groundtruth.txt) as RGB-D frames.")
        .traits(kSource);
    s.output(kFrame);
    s.required_param("path", ParamType::kString, "TUM RGB-D directory (${VAR:-default} expanded)");
    s.param("tolerance_s", 0.02, "colour/depth association window").range(0, 10).unit("s");
    s.param("depth_scale", 0.0, "raw depth units per metre; 0: camera file's depth_scale, else 5000 (TUM)")
        .min(0);
    s.param("camera_file", "", "intrinsics YAML; empty: <path>/camera.yaml when present");
    s.param("preset", "auto", "intrinsics preset when there is no camera file")
        .choices({"auto", "fr1", "fr2", "fr3"});
    s.param("depth_max_m", 10.0, "depth farther than this becomes 0 (missing)").min(0).unit("m");
    s.param("on_error", "stop", "bad frame or line: stop the run, or skip it with a counted warning")
        .choices({"stop", "skip"});
    s.param("start", 0, "first frame index").min(0);
    s.param("max_frames", 0, "frames to emit, 0 = all").min(0);
    s.param("frame_id", "camera", "header frame id");
    s.param("rate_hz", 0.0,
            "live mode: frames per second of wall time, paced by the colour stamps; 0: as fast as possible")
        .range(0, 1e4)
        .unit("Hz");
  }

  explicit TumRgbdNode(const NodeConfig& c)
      : skip_(c.params.get<std::string>("on_error") == "skip"),
        frame_id_(c.params.get<std::string>("frame_id")) {
    io::TumOptions o;
    o.tolerance_s = c.params.get<double>("tolerance_s");
    o.depth_scale = c.params.get<double>("depth_scale");
    o.camera_file = expand_env(c.params.get<std::string>("camera_file"));
    o.preset = c.params.get<std::string>("preset");
    o.depth_max_m = c.params.get<double>("depth_max_m");
    o.skip_malformed = skip_;
    const io::IoResult open = reader_.open(expand_env(c.params.get<std::string>("path")), o);
    if (!open) throw DataError(open.error);
    pending_warnings_ = open.warnings;
    next_ = static_cast<std::size_t>(c.params.get<int>("start"));
    end_ = reader_.size();
    if (const int n = c.params.get<int>("max_frames"); n > 0)
      end_ = std::min(end_, next_ + static_cast<std::size_t>(n));
    if (const double rate = c.params.get<double>("rate_hz"); rate > 0 && end_ > next_ + 1) {
      const auto& f = reader_.frames();
      const double span_s = f[end_ - 1].rgb.stamp_s - f[next_].rgb.stamp_s;  // > 0: stamps increase
      pacer_ = io::Pacer({rate * span_s / static_cast<double>(end_ - 1 - next_)});
    }
  }

  void process(Context& ctx) override {
    if (!started_) {
      started_ = true;
      ctx.set_total(static_cast<std::int64_t>(end_ > next_ ? end_ - next_ : 0));
      for (const auto& w : pending_warnings_) ctx.warn(w);
    }
    if (next_ >= end_ || ctx.stop_requested()) {
      if (pacer_.late() > 0)
        ctx.warn("rate_hz: " + std::to_string(pacer_.late()) + " frames left over 1 ms after their due time");
      ctx.finish();
      return;
    }
    // Not due yet: polled again (see io/pacer.hpp).
    if (!pacer_.wait(reader_.frames()[next_].rgb.stamp_s)) return;
    const std::size_t i = next_++;
    io::TumFrameResult r = reader_.load(i);
    if (!r) {
      if (!skip_) throw DataError(r.error);
      ctx.warn(r.error + " (frame skipped)");
      return;
    }
    Header h = ctx.header();
    h.seq = i;
    h.stamp_ns = std::llround(r.frame.stamp_s * 1e9);
    h.frame_id = frame_id_;
    ctx.emit(kFrame, std::move(r.frame), h);
  }

 private:
  io::TumReader reader_;
  bool skip_;
  std::string frame_id_;
  std::vector<std::string> pending_warnings_;
  std::size_t next_ = 0;
  std::size_t end_ = 0;
  io::Pacer pacer_{{}};
  bool started_ = false;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::TumRgbdNode, "tum_rgbd")
