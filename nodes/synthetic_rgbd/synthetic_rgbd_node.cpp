// synthetic_rgbd: the embedded default dataset: procedural room, corridor and boxes scenes
// with exact ground truth and a seeded sensor model, sigma(z) = c0 + c2 (z - z0)^2 (algo/synthetic).
// Source, one instance; >= 60 frames/s at 640x480 on one core.
//   camera: { type: synthetic_rgbd, params: { scene: corridor, seed: 7, blur_share: 0.2 } }
#include <cmath>
#include <string>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/io/playback.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/synthetic/source.hpp"

namespace rgbdflow {

class SyntheticRgbdNode : public Node {
  using O = synth::SourceOptions;
  using P = io::PlaybackOptions;
  struct NodeOptions {
    std::string frame_id = "camera";
  };

 public:
  static constexpr Output<RgbdFrame> kFrame{"frame", "colour + depth [m] + intrinsics + exact pose"};
  static constexpr Output<SyntheticTruth> kTruth{"truth", "effects applied; boxes: sizes, poses, stillness"};

  static void describe(NodeSpec& s) {
    s.doc("Renders procedural RGB-D scenes with exact ground truth and a seeded sensor.").traits(kSource);
    s.output(kFrame).output(kTruth);
    using enum synth::SceneKind;
    s.param(&O::scene, "scene", {{"room", kRoom}, {"corridor", kCorridor}, {"boxes", kBoxes}}, "scene");
    s.param(&O::frames, "frames", "frames to emit; -1: scene default (240, 300, 600)").min(-1);
    s.param(&O::path_frames, "path_frames", "frames the path is sampled into; -1: frames, 0: scene's")
        .min(-1);
    s.param(&P::start, "start", "first frame index").min(0);
    s.param(&P::max_frames, "max_frames", "emit at most N frames from start on (a prefix); 0: all").min(0);
    s.param(&O::width, "width", "depth width; 0: 640 (boxes 1280)").range(0, 8192).unit("px");
    s.param(&O::height, "height", "depth height; 0: 480 (boxes 720)").range(0, 8192).unit("px");
    s.param(&O::color_width, "color_width", "colour width; 0: 640 (boxes 1920)").range(0, 8192).unit("px");
    s.param(&O::color_height, "color_height", "colour height; 0: 480 (boxes 1080)").range(0, 8192).unit("px");
    s.param(&O::baseline_m, "baseline_m", "colour x offset; -1: 0.025 (boxes 0.015)").range(-1, 1).unit("m");
    s.param(&O::depth_min_m, "depth_min_m", "nearer depth is missing").min(0).unit("m");
    s.param(&O::depth_max_m, "depth_max_m", "farther depth is missing (colour sees it)").min(0).unit("m");
    s.param(&O::noise_c0_m, "noise_c0_m", "sigma(z)=c0+c2(z-z0)^2; -1: 0.0012, boxes 1e-4").min(-1).unit("m");
    s.param(&O::noise_c2, "noise_c2", "c2; -1: 0.0019 (boxes 0.0025)").min(-1).unit("1/m");
    s.param(&O::noise_z0_m, "noise_z0_m", "z0; -1: 0.4 (boxes 0)").min(-1).unit("m");
    using enum synth::QuantisationChoice;
    s.param(&O::quantisation, "quantisation",
            {{"auto", kSceneDefault}, {"none", kNone}, {"step", kStep}, {"disparity", kDisparity}},
            "depth quantisation; auto: step (boxes: disparity)");
    s.param(&O::quant_step_m, "quant_step_m", "step quantisation").min(1e-6).unit("m");
    s.param(&O::disparity_step_px, "disparity_step_px", "disparity quantisation").min(1e-6).unit("px");
    s.param(&O::stereo_baseline_m, "stereo_baseline_m", "disparity model baseline").min(1e-4).unit("m");
    s.param(&O::grazing_deg, "grazing_deg", "incidence where depth goes missing").range(0, 90).unit("deg");
    s.param(&O::dropout_share, "dropout_share", "share of randomly missing depth pixels").range(0, 1);
    s.param(&O::blur_share, "blur_share", "share of frames with colour motion blur").range(0, 1);
    s.param(&O::blur_px, "blur_px", "motion blur length").range(0, 200).unit("px");
    s.param(&O::noisy_share, "noisy_share", "share of frames with depth sigma * noisy_scale").range(0, 1);
    s.param(&O::noisy_scale, "noisy_scale", "depth sigma multiplier on noisy frames").range(0, 100);
    s.param(&O::exposure_share, "exposure_share", "share of frames with an exposure deviation").range(0, 1);
    s.param(&O::exposure_gain_min, "exposure_gain_min", "smallest exposure gain").range(0, 10);
    s.param(&O::exposure_gain_max, "exposure_gain_max", "largest exposure gain").range(0, 10);
    s.param(&O::seed, "seed", "seed of every random effect (frame i depends on seed and i)").min(0);
    s.param(&O::fps, "fps", "frame rate: stamp = index / fps").range(1e-3, 1e4).unit("Hz");
    s.param(&P::rate_hz, "rate_hz", "live mode: frames per wall second; 0: unpaced").range(0, 1e4).unit("Hz");
    s.param(&P::late, "late", io::late_names(),
            "live mode, a frame the graph is too slow for: wait | skip it");
    s.param(&O::camera_height_m, "camera_height_m", "boxes: camera above platform").range(0.1, 5).unit("m");
    s.param(&O::box_empty_frames, "box_empty_frames", "boxes: empty frames before each box").min(0);
    s.param(&O::box_move_frames, "box_move_frames", "boxes: frames to slide a box in (and out)").min(1);
    s.param(&O::box_still_frames, "box_still_frames", "boxes: frames a box is held still").min(1);
    using enum synth::BoxMode;
    s.param(&O::box_mode, "box_mode", {{"single", kSingle}, {"mixed", kMixed}},
            "boxes: one box per cycle, or mixed (single, pair, single, border, single, non-box)");
    s.param(&O::threads, "threads", "render threads (cv::parallel_for_)").range(1, 64);
    s.param(&NodeOptions::frame_id, "frame_id", "header frame id");
  }

  explicit SyntheticRgbdNode(const NodeConfig& c)
      : source_(c.params.bind<O>()),
        playback_(c.params.bind<P>(), static_cast<std::size_t>(source_.frames()),
                  [this](std::size_t i) { return source_.stamp_s(static_cast<int>(i)); }),
        node_(c.params.bind<NodeOptions>()) {}

  void process(Context& ctx) override {
    if (!started_) {
      started_ = true;
      ctx.set_total(static_cast<std::int64_t>(playback_.total()));
    }
    if (playback_.done() || ctx.stop_requested()) {
      if (const std::string w = playback_.late_warning(); !w.empty()) ctx.warn(w);
      ctx.finish();
      return;
    }
    if (!playback_.due(source_.stamp_s(static_cast<int>(playback_.next())))) return;  // polled again
    synth::SourceFrame f = source_.render(static_cast<int>(playback_.take()));
    ctx.set_total(static_cast<std::int64_t>(playback_.expected()));  // falls with late: skip
    Header h = ctx.header();
    h.seq = f.frame.index;
    h.stamp_ns = std::llround(f.frame.stamp_s * 1e9);
    h.frame_id = node_.frame_id;
    ctx.emit(kFrame, std::move(f.frame), h);
    ctx.emit(kTruth, std::move(f.truth), h);
  }

 private:
  synth::Source source_;
  io::Playback playback_;
  NodeOptions node_;
  bool started_ = false;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::SyntheticRgbdNode, "synthetic_rgbd")
