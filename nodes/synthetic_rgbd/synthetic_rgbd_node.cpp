// synthetic_rgbd: the embedded default dataset. Renders procedurally textured scenes
// with exact ground truth, no files: `room` (meeting room with a table, 240 frames),
// `corridor` (26.5 m, 300 frames; walls beyond 3 m in colour only) and `boxes`
// (production line: boxes of random known size slide in, are held still, slide out;
// static camera above a platform; D435-like 1280x720 depth, 1920x1080 colour).
//
// Inputs:  none (source)
// Outputs: frame  RgbdFrame       colour (BGR) + depth CV_32F [m] (0 = missing), both
//                                 intrinsics, T_color_depth, exact T_world_camera_gt (depth
//                                 camera -> world); header seq = frame index, stamp = index/fps
//          truth  SyntheticTruth  per frame: effects applied (blur, exposure) and, for boxes,
//                                 the true box sizes / poses / stationarity and the platform plane
// Params (0 or -1 = the scene's default):
//          scene            string  room     room | corridor | boxes
//          frames           int     -1       frames to emit (-1: 240 / 300 / 600); with path_frames
//                                            -1 the whole path is resampled to this many frames
//          path_frames      int     -1       frames the scene's path is sampled into: -1 = frames
//                                            (the default: a short run covers the whole path, fast),
//                                            0 = the scene default (a short run is the first `frames`
//                                            frames of the standard sequence, at its speed), N > 0
//          start            int     0        first frame index
//          max_frames       int     0        emit at most this many frames from `start` on, of the
//                                            sequence `frames` / `path_frames` define (0 = all): a
//                                            short run that is a prefix of the full one, at its speed
//          width, height    int     0        depth image [px] (0: 640x480; boxes 1280x720), same FOV
//          color_width, color_height int 0   colour image [px] (0: 640x480; boxes 1920x1080)
//          baseline_m       double  -1       depth -> colour offset along x (-1: 0.025; boxes 0.015) [m]
//          depth_min_m      double  0.1      nearer depth is missing [m]
//          depth_max_m      double  3.0      farther depth is missing; colour still sees it [m]
//          noise_c0_m, noise_c2, noise_z0_m  double -1  sigma(z) = c0 + c2 (z - z0)^2
//                                            (-1: 0.0012, 0.0019, 0.4; boxes 0.0001, 0.0025, 0); 0, 0: exact
//          quantisation     string  auto     auto | none | step | disparity (auto: step; boxes disparity)
//          quant_step_m     double  0.001    step quantisation [m]
//          disparity_step_px double 0.03125  disparity quantisation [px], with stereo_baseline_m 0.05 [m]
//          grazing_deg      double  80       incidence above which depth is missing [deg] (90: off)
//          dropout_share    double  0        random missing depth pixels
//          noisy_share, noisy_scale  double 0, 3     share of frames whose depth sigma is scaled
//          blur_share, blur_px       double 0, 8     share of frames with colour motion blur, length [px]
//          exposure_share   double  0        share of frames with exposure / colour deviation,
//          exposure_gain_min/max     double 0.6/1.5  gain range (per-channel deviation color_shift 0.08)
//          seed             int     1        every random effect; frame i depends only on (seed, i)
//          fps              double  30       timestamps = index / fps [Hz]
//          rate_hz          double  0        live mode: emit at this many frames per second of
//                                            wall time (frame i due at (i - start) / rate_hz after
//                                            the first); 0 = as fast as possible
//          camera_height_m  double  0.3      boxes: camera above the platform [m]
//          box_empty_frames, box_move_frames, box_still_frames  int 10, 10, 30   boxes timing
//          box_mode         string  single   boxes: single | mixed (cycles of single, pair, single,
//                                            border-crossing, single, non-box L-shape; see BoxTruth)
//          threads          int     1        > 1: render bands with cv::parallel_for_
//          frame_id         string  camera   header frame id
// Threading: source, one instance; renders >= 60 frames/s at 640x480 on one core.
//
//   camera:
//     type: synthetic_rgbd
//     params: { scene: corridor, depth_max_m: 3.0, seed: 7, blur_share: 0.2 }
//
// Implements the depth-sensor model sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 m and the
// camera model of Eq. (1) (u = fx x / z + cx) of the enhanced-mapping method.
#include <cmath>
#include <memory>
#include <string>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/io/pacer.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/synthetic/render.hpp"

namespace rgbdflow {
namespace {

PinholeCamera to_pinhole(const synth::Camera& c) { return {c.width, c.height, c.fx, c.fy, c.cx, c.cy}; }

const char* event_name(synth::BoxEvent e) {
  switch (e) {
    case synth::BoxEvent::kSingle:
      return "single";
    case synth::BoxEvent::kPair:
      return "pair";
    case synth::BoxEvent::kBorder:
      return "border";
    case synth::BoxEvent::kNonBox:
      return "non_box";
  }
  return "?";
}

}  // namespace

class SyntheticRgbdNode : public Node {
 public:
  static constexpr Output<RgbdFrame> kFrame{"frame",
                                            "colour + depth [m] + intrinsics + exact ground-truth pose"};
  static constexpr Output<SyntheticTruth> kTruth{"truth",
                                                 "effects applied; boxes: true sizes, poses, stationarity"};

  static void describe(NodeSpec& s) {
    s.doc(
         "Renders procedural RGB-D scenes (room, corridor, boxes) with exact ground truth and a seeded "
         "sensor model.")
        .traits(kSource);
    s.output(kFrame).output(kTruth);
    s.param("scene", "room", "scene to render").choices({"room", "corridor", "boxes"});
    s.param("frames", -1, "frames to emit; -1: scene default (240, 300, 600)").min(-1);
    s.param("path_frames", -1,
            "frames the path is sampled into; -1: = frames (the whole path, resampled), 0: scene default "
            "(frames = the first N of the standard sequence)")
        .min(-1);
    s.param("start", 0, "first frame index").min(0);
    s.param("max_frames", 0,
            "emit at most this many frames from start on, of the same sequence (the first N of the full "
            "run); 0 = all")
        .min(0);
    s.param("width", 0, "depth width, 0: scene default (640; boxes 1280)").range(0, 8192).unit("px");
    s.param("height", 0, "depth height, 0: scene default (480; boxes 720)").range(0, 8192).unit("px");
    s.param("color_width", 0, "colour width, 0: scene default (640; boxes 1920)").range(0, 8192).unit("px");
    s.param("color_height", 0, "colour height, 0: scene default (480; boxes 1080)").range(0, 8192).unit("px");
    s.param("baseline_m", -1.0, "depth-to-colour offset along x; -1: 0.025 (boxes 0.015)")
        .range(-1, 1)
        .unit("m");
    s.param("depth_min_m", 0.1, "nearer depth is missing").min(0).unit("m");
    s.param("depth_max_m", 3.0, "farther depth is missing (colour still sees it)").min(0).unit("m");
    s.param("noise_c0_m", -1.0, "sigma(z) = c0 + c2 (z - z0)^2: c0; -1: 0.0012 (boxes 0.0001)")
        .min(-1)
        .unit("m");
    s.param("noise_c2", -1.0, "c2; -1: 0.0019 (boxes 0.0025)").min(-1).unit("1/m");
    s.param("noise_z0_m", -1.0, "z0; -1: 0.4 (boxes 0)").min(-1).unit("m");
    s.param("quantisation", "auto", "depth quantisation; auto: step (boxes: disparity)")
        .choices({"auto", "none", "step", "disparity"});
    s.param("quant_step_m", 0.001, "step quantisation").min(1e-6).unit("m");
    s.param("disparity_step_px", 0.03125, "disparity quantisation").min(1e-6).unit("px");
    s.param("stereo_baseline_m", 0.05, "baseline of the disparity model (with the depth fx)")
        .min(1e-4)
        .unit("m");
    s.param("grazing_deg", 80.0, "incidence angle above which depth is missing; 90: off")
        .range(0, 90)
        .unit("deg");
    s.param("dropout_share", 0.0, "share of randomly missing depth pixels").range(0, 1);
    s.param("blur_share", 0.0, "share of frames with colour motion blur").range(0, 1);
    s.param("blur_px", 8.0, "motion blur length").range(0, 200).unit("px");
    s.param("noisy_share", 0.0, "share of frames with depth noise scaled by noisy_scale").range(0, 1);
    s.param("noisy_scale", 3.0, "depth sigma multiplier on noisy frames").range(0, 100);
    s.param("exposure_share", 0.0, "share of frames with an exposure / colour deviation").range(0, 1);
    s.param("exposure_gain_min", 0.6, "smallest exposure gain").range(0, 10);
    s.param("exposure_gain_max", 1.5, "largest exposure gain").range(0, 10);
    s.param("seed", 1, "seed of every random effect (frame i depends only on seed and i)").min(0);
    s.param("fps", 30.0, "frame rate: stamp = index / fps").range(1e-3, 1e4).unit("Hz");
    s.param("rate_hz", 0.0,
            "live mode: frames per second of wall time (paced by the stamps); 0: as fast as possible")
        .range(0, 1e4)
        .unit("Hz");
    s.param("camera_height_m", 0.3, "boxes: camera height above the platform").range(0.1, 5).unit("m");
    s.param("box_empty_frames", 10, "boxes: empty-platform frames before each box").min(0);
    s.param("box_move_frames", 10, "boxes: frames to slide a box in (and out)").min(1);
    s.param("box_still_frames", 30, "boxes: frames a box is held still").min(1);
    s.param("box_mode", "single",
            "boxes: single box per cycle, or mixed (single, pair, single, border, single, non-box)")
        .choices({"single", "mixed"});
    s.param("threads", 1, "render threads (cv::parallel_for_); 1: none").range(1, 64);
    s.param("frame_id", "camera", "header frame id");
  }

  explicit SyntheticRgbdNode(const NodeConfig& c) : frame_id_(c.params.get<std::string>("frame_id")) {
    const Params& p = c.params;
    synth::SequenceOptions so;
    so.kind = synth::parse_scene_kind(p.get<std::string>("scene"));
    const int frames = p.get<int>("frames"), path_frames = p.get<int>("path_frames");
    so.frames = path_frames == -1 ? frames : path_frames == 0 ? -1 : path_frames;
    so.seed = static_cast<std::uint64_t>(p.get<std::int64_t>("seed"));
    so.camera_height_m = p.get<double>("camera_height_m");
    so.box_empty_frames = p.get<int>("box_empty_frames");
    so.box_move_frames = p.get<int>("box_move_frames");
    so.box_still_frames = p.get<int>("box_still_frames");
    so.box_mixed = p.get<std::string>("box_mode") == "mixed";
    sequence_ = std::make_unique<synth::Sequence>(so);
    end_ = frames < 0 ? sequence_->frames() : std::min(frames, sequence_->frames());

    synth::SensorOptions o = synth::default_sensor(so.kind);
    if (p.get<int>("width") > 0 || p.get<int>("height") > 0)
      o.depth_camera = o.depth_camera.scaled(size_or(p, "width", o.depth_camera.width),
                                             size_or(p, "height", o.depth_camera.height));
    if (p.get<int>("color_width") > 0 || p.get<int>("color_height") > 0)
      o.color_camera = o.color_camera.scaled(size_or(p, "color_width", o.color_camera.width),
                                             size_or(p, "color_height", o.color_camera.height));
    if (const double b = p.get<double>("baseline_m"); b >= 0)
      o.T_color_depth.translation() = Eigen::Vector3d(-b, 0, 0);
    o.depth_min_m = p.get<double>("depth_min_m");
    o.depth_max_m = p.get<double>("depth_max_m");
    if (const double v = p.get<double>("noise_c0_m"); v >= 0) o.noise_c0_m = v;
    if (const double v = p.get<double>("noise_c2"); v >= 0) o.noise_c2 = v;
    if (const double v = p.get<double>("noise_z0_m"); v >= 0) o.noise_z0_m = v;
    if (const std::string q = p.get<std::string>("quantisation"); q != "auto")
      o.quantisation = synth::parse_quantisation(q);
    o.quant_step_m = p.get<double>("quant_step_m");
    o.disparity_step_px = p.get<double>("disparity_step_px");
    o.stereo_baseline_m = p.get<double>("stereo_baseline_m");
    o.grazing_deg = p.get<double>("grazing_deg");
    o.dropout_share = p.get<double>("dropout_share");
    o.blur_share = p.get<double>("blur_share");
    o.blur_px = p.get<double>("blur_px");
    o.noisy_share = p.get<double>("noisy_share");
    o.noisy_scale = p.get<double>("noisy_scale");
    o.exposure_share = p.get<double>("exposure_share");
    o.exposure_gain_min = p.get<double>("exposure_gain_min");
    o.exposure_gain_max = p.get<double>("exposure_gain_max");
    o.seed = so.seed;
    o.threads = p.get<int>("threads");
    renderer_ = std::make_unique<synth::Renderer>(o);
    fps_ = p.get<double>("fps");
    pacer_ = io::Pacer({p.get<double>("rate_hz") / fps_});
    next_ = p.get<int>("start");
    if (const int n = p.get<int>("max_frames"); n > 0) end_ = std::min(end_, next_ + n);
    source_ = std::string("synthetic:") + synth::scene_kind_name(so.kind);
  }

  void process(Context& ctx) override {
    const int end = end_;
    if (!started_) {
      started_ = true;
      ctx.set_total(std::max(0, end - next_));
    }
    if (next_ >= end || ctx.stop_requested()) {
      if (pacer_.late() > 0)
        ctx.warn("rate_hz: " + std::to_string(pacer_.late()) + " frames left over 1 ms after their due time");
      ctx.finish();
      return;
    }
    if (!pacer_.wait(next_ / fps_)) return;  // not due yet: polled again (see io/pacer.hpp)
    const int i = next_++;
    const Eigen::Isometry3d T_world_camera = sequence_->T_world_camera(i);
    synth::RenderedFrame r =
        renderer_->render(sequence_->scene_at(i), T_world_camera, static_cast<std::uint64_t>(i));
    const synth::SensorOptions& o = renderer_->options();

    RgbdFrame f;
    f.color = r.color;
    f.depth = r.depth;
    f.color_camera = to_pinhole(o.color_camera);
    f.depth_camera = to_pinhole(o.depth_camera);
    f.T_color_depth = o.T_color_depth;
    f.stamp_s = i / fps_;
    f.T_world_camera_gt = T_world_camera;
    f.source = source_;
    f.index = static_cast<std::uint64_t>(i);

    SyntheticTruth t;
    t.index = f.index;
    t.T_world_camera = T_world_camera;
    t.blurred = r.effects.blurred;
    t.blur_px = r.effects.blur_px;
    t.noise_scale = r.effects.noise_scale;
    t.exposure_changed = r.effects.exposure_changed;
    t.gain_bgr = r.effects.gain_bgr;
    t.platform_plane = sequence_->platform_plane();
    for (const auto& b : sequence_->boxes_at(i)) {
      BoxTruth bt;
      bt.id = b.id;
      bt.part = b.part;
      bt.event = event_name(b.event);
      bt.is_box = b.is_box;
      bt.size_m = b.size_m;
      bt.T_world_box = b.T_world_box;
      bt.stationary = b.stationary;
      bt.fully_visible = synth::box_fully_visible(b, o.depth_camera, T_world_camera);
      t.boxes.push_back(bt);
    }

    Header h = ctx.header();
    h.seq = f.index;
    h.stamp_ns = std::llround(f.stamp_s * 1e9);
    h.frame_id = frame_id_;
    ctx.emit(kFrame, std::move(f), h);
    ctx.emit(kTruth, std::move(t), h);
  }

 private:
  static int size_or(const Params& p, const char* name, int fallback) {
    const int v = p.get<int>(name);
    return v > 0 ? v : fallback;
  }

  std::unique_ptr<synth::Sequence> sequence_;
  std::unique_ptr<synth::Renderer> renderer_;
  std::string frame_id_;
  std::string source_;
  double fps_ = 30;
  io::Pacer pacer_{{}};
  int next_ = 0;
  int end_ = 0;  ///< one past the last frame index emitted
  bool started_ = false;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::SyntheticRgbdNode, "synthetic_rgbd")
