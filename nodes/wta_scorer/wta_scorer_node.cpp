// wta_scorer: winner-take-all quality of each frame. Sharpness = share of the
// normalised, centred Fourier log-magnitude above `threshold`; per plane flatness =
// area / depth error (RMS, absolute: the plane map keeps the most accurate plane); per
// frame flatness = plane area / depth error referred to error_ref_depth_m (noise grows
// ~z^2, so a noisy frame that keeps only its near planes still shows its noise, see
// wta_scorer/algo/frame_quality.hpp); with planes and poses, each plane is matched against the global
// WTA plane map (fitness = overlap area / plane error; the flattest observation of a
// map plane wins, others are not averaged in). Frames under the gates are marked
// gated and are not passed on through `frame` (the runtime releases their partners).
//
// Inputs:  frame          RgbdFrame       colour image (sharpness); passed through when not gated
//          planes         Planes          optional: planes of the same frame (flatness)
//          pose           PoseStamped     optional: T_world_camera of the frame (fitness, plane map)
// Outputs: quality        Quality         per frame: score, sharpness, flatness, fitness, gated
//          plane_quality  PlaneQualities  per plane: area, RMS, flatness, map match, fitness
//          frame          RgbdFrame       the frames that were not gated
//          map            PlaneMap        the WTA plane map (every map_every frames and at the end)
//          map_cloud      PointCloud      its occupied cells, coloured per plane (at the end)
// Params:  threshold            double 0.45  spectrum threshold, (0, 1)
//          max_side_px          int    0     shrink the image first (0: full resolution) [px]
//          min_sharpness        double 0     absolute gate (0: off)
//          min_sharpness_ratio  double 0     gate below this share of the running median (0: off)
//          min_flatness_m       double 0     absolute gate on frame flatness [m] (0: off)
//          min_flatness_ratio   double 0     relative gate on frame flatness (0: off)
//          history              int    15    frames of the running medians
//          error_ref_depth_m    double 1.0   frame depth error referred to this depth (0: raw RMS) [m]
//          cell_m               double 0.05  plane-map occupancy cell [m]
//          match_angle_deg      double 5     plane-map match: normal angle [deg]
//          match_offset_m       double 0.05  plane-map match: plane distance [m]
//          map_every            int    0     emit `map` every n frames (0: only at the end)
// Threading: stateful (running medians, plane map), one instance; ~12 ms per 640x480 frame.
//
//   score:
//     type: wta_scorer
//     inputs: { frame: camera.frame, planes: planes.planes, pose: gt.pose }
//     params: { min_sharpness_ratio: 0.8 }
//
// Implements the winner-take-all quality terms: sharpness (share of the spectrum above
// a threshold), flatness = area / depth error, fitness = overlap area / plane error.
#include <cmath>
#include <memory>
#include <optional>

#include "planes/algo/plane_fit.hpp"
#include "planes/algo/wta_plane_map.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "wta_scorer/algo/frame_quality.hpp"
#include "wta_scorer/algo/sharpness.hpp"

namespace rgbdflow {

class WtaScorerNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrameIn{"frame", "RGB-D frame (colour used for sharpness)"};
  static constexpr Input<Planes> kPlanes{"planes", "planes of the frame (flatness)", true};
  static constexpr Input<PoseStamped> kPose{"pose", "T_world_camera of the frame (fitness, plane map)", true};
  static constexpr Output<Quality> kQuality{"quality", "per-frame quality (vdb_fusion mode wta)"};
  static constexpr Output<PlaneQualities> kPlaneQuality{"plane_quality", "per-plane flatness and fitness"};
  static constexpr Output<RgbdFrame> kFrameOut{"frame", "frames that were not gated"};
  static constexpr Output<PlaneMap> kMap{"map", "global winner-take-all plane map"};
  static constexpr Output<PointCloud> kMapCloud{"map_cloud", "plane-map cells, coloured per plane"};

  static void describe(NodeSpec& s) {
    s.doc("Winner-take-all frame quality (sharpness, flatness, fitness), gating and the WTA plane map.");
    s.input(kFrameIn).input(kPlanes).input(kPose);
    s.output(kQuality).output(kPlaneQuality).output(kFrameOut).output(kMap).output(kMapCloud);
    s.param("threshold", 0.45, "threshold on the normalised log spectrum").range(0.01, 0.99);
    s.param("max_side_px", 0, "shrink the image first so its longer side is at most this; 0: off")
        .min(0)
        .unit("px");
    s.param("min_sharpness", 0.0, "absolute sharpness gate; 0: off").range(0, 1);
    s.param("min_sharpness_ratio", 0.0, "gate below this share of the running median sharpness; 0: off")
        .range(0, 1);
    s.param("min_flatness_m", 0.0, "absolute frame-flatness gate; 0: off").min(0).unit("m");
    s.param("min_flatness_ratio", 0.0, "gate below this share of the running median flatness; 0: off")
        .range(0, 1);
    s.param("history", 15, "frames in the running medians").range(1, 1000);
    s.param("error_ref_depth_m", 1.0,
            "frame flatness: plane RMS referred to this depth (noise ~ z^2); 0: raw RMS")
        .min(0)
        .unit("m");
    s.param("cell_m", 0.05, "plane-map occupancy cell").range(0.001, 1).unit("m");
    s.param("match_angle_deg", 5.0, "plane-map match: normal angle").range(0, 90).unit("deg");
    s.param("match_offset_m", 0.05, "plane-map match: plane distance").min(0).unit("m");
    s.param("map_every", 0, "emit the plane map every n frames; 0: only at the end").min(0);
  }

  explicit WtaScorerNode(const NodeConfig& c) {
    const Params& p = c.params;
    sharp_.threshold = p.get<double>("threshold");
    sharp_.max_side_px = p.get<int>("max_side_px");
    wta::GateOptions g;
    g.min_sharpness = p.get<double>("min_sharpness");
    g.min_sharpness_ratio = p.get<double>("min_sharpness_ratio");
    g.min_flatness_m = p.get<double>("min_flatness_m");
    g.min_flatness_ratio = p.get<double>("min_flatness_ratio");
    g.history = p.get<int>("history");
    g.error_ref_depth_m = p.get<double>("error_ref_depth_m");
    gate_ = wta::QualityGate(g);
    planes::WtaMapOptions m;
    m.cell_m = p.get<double>("cell_m");
    m.match_angle_deg = p.get<double>("match_angle_deg");
    m.match_offset_m = p.get<double>("match_offset_m");
    map_ = planes::WtaPlaneMap(m);
    map_every_ = p.get<int>("map_every");
  }

  void process(Context& ctx) override {
    const auto frame = ctx.get(kFrameIn);
    const auto pl = ctx.get(kPlanes);
    const auto pose = ctx.get(kPose);
    const double sharpness = wta::spectral_sharpness(frame->color, sharp_);
    std::optional<std::vector<wta::PlaneArea>> areas;
    if (pl) {
      areas.emplace();
      for (const auto& p : pl->planes) areas->push_back({p.area_m2, p.rms_m, p.centroid.z()});
    }
    const wta::FrameQuality fq = gate_.evaluate(sharpness, areas);
    Quality q{fq.score, fq.sharpness, fq.flatness_m, 0.0, fq.gated, fq.status};

    PlaneQualities pq;
    pq.index = frame->index;
    double overlap = 0, overlap_sq = 0;
    for (const auto& p : pl ? pl->planes : std::vector<Plane>{}) {
      PlaneQuality r;
      r.label = p.label;
      r.area_m2 = p.area_m2;
      r.rms_m = p.rms_m;
      r.flatness = planes::flatness(p.area_m2, p.rms_m);
      if (pose && pose->valid && !fq.gated) {
        // World plane of this observation: n_w = R n, d_w = d - n_w . t.
        const Eigen::Isometry3d& T = pose->T_world_camera;
        planes::WorldPlaneObservation o;
        o.normal = T.linear() * p.normal;
        o.d = p.d - o.normal.dot(T.translation());
        o.flatness = r.flatness;
        o.rms_m = p.rms_m;
        o.index = frame->index;
        const Eigen::Isometry3f Tf = T.cast<float>();
        for (const auto& s : p.samples) o.samples.push_back(Tf * s);
        const planes::WtaInsertResult w = map_.insert(o);
        r.map_plane = w.matched ? w.map_plane : -1;
        r.overlap_m2 = w.overlap_m2;
        r.map_rms_m = w.map_rms_m;
        r.fitness = w.fitness;
        r.won = w.won;
        overlap += w.overlap_m2;
        overlap_sq += w.overlap_m2 * w.map_rms_m * w.map_rms_m;
      }
      pq.planes.push_back(r);
    }
    // Fitness of the frame as a local map: overlap area / overlap-weighted RMS error.
    if (overlap > 0) q.fitness = planes::flatness(overlap, std::sqrt(overlap_sq / overlap));
    if (pose && pose->valid && !fq.gated) ++map_frames_;

    ctx.emit(kQuality, std::move(q));
    ctx.emit(kPlaneQuality, std::move(pq));
    if (!fq.gated) ctx.emit(kFrameOut, frame);
    if (map_every_ > 0 && map_frames_ > 0 && map_frames_ % map_every_ == 0) ctx.emit(kMap, snapshot());
    last_ = ctx.header();
  }

  void flush(Context& ctx) override {
    if (map_.planes().empty()) return;
    ctx.emit(kMap, snapshot(), last_);
    PointCloud cloud;
    for (std::size_t i = 0; i < map_.planes().size(); ++i) {
      const std::uint64_t h = i * 0x9E3779B97F4A7C15ull;
      const std::array<std::uint8_t, 3> rgb{static_cast<std::uint8_t>(64 + (h >> 56) % 192),
                                            static_cast<std::uint8_t>(64 + (h >> 48) % 192),
                                            static_cast<std::uint8_t>(64 + (h >> 40) % 192)};
      for (const auto& x : map_.cell_centres(map_.planes()[i])) {
        cloud.points.push_back(x);
        cloud.normals.push_back(map_.planes()[i].normal.cast<float>());
        cloud.colors.push_back(rgb);
      }
    }
    ctx.emit(kMapCloud, std::move(cloud), last_);
  }

 private:
  PlaneMap snapshot() const {
    PlaneMap m;
    m.cell_m = map_.options().cell_m;
    m.revision = map_frames_;
    for (const auto& p : map_.planes())
      m.planes.push_back({p.normal, p.d, p.flatness, p.rms_m, p.source_index, p.observations, map_.area_m2(p),
                          map_.cell_centres(p)});
    return m;
  }

  wta::SharpnessOptions sharp_;
  wta::QualityGate gate_;
  planes::WtaPlaneMap map_;
  int map_every_ = 0;
  std::uint64_t map_frames_ = 0;
  Header last_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::WtaScorerNode, "wta_scorer")
