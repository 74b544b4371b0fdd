// vdb_fusion: integrates RGB-D frames into a sparse OpenVDB TSDF and, at end of
// stream (flush: also on error and Ctrl-C), writes map.vdb, mesh.ply and preview.png.
//
// Inputs:  frame   RgbdFrame    depth (+ colour), placed by `pose_source`
//          pose    PoseStamped  (optional) estimated T_world_camera (pose_source: input); a frame
//                               waits for its pose (seq join; the frame queue bounds the wait),
//                               a frame without one is counted and not fused
//          quality Quality      (optional) per-frame score for mode wta; gated -> frame skipped
//          points  PointCloud   (optional) triangulated colour points (frame "world", or
//                               "camera" = this step's camera), fused so the map reaches
//                               past the depth range
//          stereo  StereoDepth  (optional) dense depth from colour (dense_stereo), fused only
//                               in (depth_max_m, stereo_far_m] with weight min(1, (sigma_ref /
//                               sigma_z)^2), never over voxels above stereo_max_voxel_weight
// Outputs: map     TsdfMap      snapshot every `map_every` frames (deep copy) and at the end
//          update   MapUpdate   leaf blocks changed since the previous update, every `update_every` frames
//          mesh    TriangleMesh  zero level set at the end (openvdb::tools::volumeToMesh)
// Params:  voxel_m 0.01 m; truncation_m 0.04 m; mode weighted|wta (weighted);
//          max_weight 100; depth_min_m 0.1 m; depth_max_m 4.0 m; color true;
//          weight_falloff true; wta_band 0.1; alloc_stride_px 4; points_weight 1;
//          points_radius_m 0.02 m; map_every 0 (0: only at the end); update_every 10 (0: never);
//          vdb_file map.vdb, mesh_file mesh.ply, preview_file preview.png ("" = not written;
//          relative to the output directory); mesh_adaptivity 0; preview_width 640 px,
//          preview_height 480 px, preview_fov_deg 60, preview_pose [] (tx ty tz qx qy qz qw
//          of T_world_camera; empty = automatic, along the middle frame's optical axis).
// Threading: one instance (stateful sink); integration runs tbb::parallel_for over pixel
//   rows and leaf blocks in TBB's shared arena (no own threads).
// Equations: projective TSDF, running weighted average (Curless & Levoy 1996),
//   F' = (W F + w tsdf) / (W + w); wta (winner-take-all) keeps per voxel the observation
//   of the best quality score, averaging only within a relative band (wta_band); without
//   a Quality input the score is 1 / sigma(z)^2 of the Kinect noise model.
//
//   fuse:
//     type: vdb_fusion
//     inputs: { frame: camera.frame, pose: trajectory.pose, quality: scorer.quality }
//     params: { voxel_m: 0.01, truncation_m: 0.04, mode: wta }
//     publish: { update: rgbdflow/map/update }
#include <cmath>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/io/atomic_file.hpp"
#include "rgbdflow/io/ply.hpp"
#include "rgbdflow/payloads.hpp"
#include "vdb_fusion/algo/tsdf_volume.hpp"

namespace rgbdflow {

class VdbFusionNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "depth (+ colour) frame"};
  static constexpr Input<PoseStamped> kPose{"pose", "T_world_camera of the frame (pose_source: input)", true};
  static constexpr Input<Quality> kQuality{"quality", "per-frame quality score (mode wta)", true};
  static constexpr Input<PointCloud> kPoints{"points", "triangulated points beyond the depth range", true};
  static constexpr Input<StereoDepth> kStereo{"stereo", "dense depth from colour beyond the depth range",
                                              true};
  static constexpr Output<TsdfMap> kMap{"map", "TSDF map snapshot"};
  static constexpr Output<MapUpdate> kUpdate{"update", "leaf blocks changed since the previous update"};
  static constexpr Output<TriangleMesh> kMesh{"mesh", "mesh of the zero level set (end of stream)"};

  static void describe(NodeSpec& s) {
    s.doc("Sparse OpenVDB TSDF fusion (weighted or winner-take-all); writes .vdb, mesh and preview.")
        .traits(kSink);
    s.input(kFrame).input(kPose).input(kQuality).input(kPoints).output(kMap).output(kUpdate).output(kMesh);
    s.input(kStereo);
    s.param("pose_source", "input",
            "where a frame's pose comes from: input (the pose port; frames without one are not fused) | "
            "ground_truth (the frame's own ground truth; for evaluation)")
        .choices({"input", "ground_truth"});
    s.param("voxel_m", 0.01, "voxel edge").range(0.001, 1.0).unit("m");
    s.param("truncation_m", 0.04, "TSDF truncation distance").range(0.002, 2.0).unit("m");
    s.param("mode", "weighted", "fusion rule").choices({"weighted", "wta"});
    s.param("max_weight", 100.0, "weight cap").range(1, 1e6);
    s.param("depth_min_m", 0.1, "nearer depth is missing").min(0).unit("m");
    s.param("depth_max_m", 4.0, "farther depth is missing (Kinect 65535 mm too)").min(0).unit("m");
    s.param("color", true, "keep a colour grid");
    s.param("weight_falloff", true, "linear weight decay behind the surface (false: constant weight)");
    s.param("wta_band", 0.1, "wta: relative score band averaged instead of replaced").range(0, 10);
    s.param("alloc_stride_px", 4, "allocate blocks from every n-th pixel").range(1, 16).unit("px");
    s.param("points_weight", 1.0, "observation weight of a triangulated point").range(0, 1e3);
    s.param("points_radius_m", 0.02, "a point updates voxels this close to its ray").range(0, 1).unit("m");
    s.param("stereo_far_m", 8.0, "stereo: farther depth is not fused").min(0).unit("m");
    s.param("stereo_max_voxel_weight", 1.0,
            "stereo: voxels above this weight (1 = one sensor frame) are kept")
        .min(0);
    s.param("map_every", 0, "frames between TsdfMap snapshots (deep copies); 0 = only at the end").min(0);
    s.param("update_every", 10, "frames between MapUpdate messages (changes accumulate); 0 = never").min(0);
    s.param("vdb_file", "map.vdb", "OpenVDB file (\"\" = none; relative: output directory)");
    s.param("mesh_file", "mesh.ply", "binary PLY mesh (\"\" = none)");
    s.param("preview_file", "preview.png", "ray-cast preview picture (\"\" = none)");
    s.param("mesh_adaptivity", 0.0, "volumeToMesh adaptivity").range(0, 1);
    s.param("preview_width", 640, "preview width").range(16, 8192).unit("px");
    s.param("preview_height", 480, "preview height").range(16, 8192).unit("px");
    s.param("preview_fov_deg", 60.0, "preview vertical field of view").range(5, 170).unit("deg");
    s.param("preview_pose", std::vector<double>{},
            "preview T_world_camera: tx ty tz qx qy qz qw; [] = automatic");
    s.check([](const NodeConfig& c, ParamErrors& e) {
      const Params& p = c.params;
      if (const auto n = p.get<std::vector<double>>("preview_pose").size(); n != 0 && n != 7)
        e.error("preview_pose", "expected 0 or 7 numbers (tx ty tz qx qy qz qw), got " + std::to_string(n));
      if (p.get<std::string>("pose_source") == "input" && !c.connected(kPose))
        e.error(
            "pose_source",
            "'input' needs input 'pose' connected (connect it, or set pose_source: ground_truth to fuse at "
            "the frames' true poses)");
    });
  }

  explicit VdbFusionNode(const NodeConfig& c)
      : config_(c), pose_from_truth_(c.params.get<std::string>("pose_source") == "ground_truth") {
    const Params& p = c.params;
    // pose_source 'input' with 'pose' unconnected: refused by s.check() above.
    vdb::TsdfOptions o;
    o.voxel_m = p.get<double>("voxel_m");
    o.truncation_m = p.get<double>("truncation_m");
    o.mode = *vdb::parse_fusion_mode(p.get<std::string>("mode"));  // choices checked by the loader
    o.max_weight = p.get<float>("max_weight");
    o.depth_min_m = p.get<double>("depth_min_m");
    o.depth_max_m = p.get<double>("depth_max_m");
    o.color = p.get<bool>("color");
    o.weight_falloff = p.get<bool>("weight_falloff");
    o.wta_band = p.get<double>("wta_band");
    o.alloc_stride_px = p.get<int>("alloc_stride_px");
    o.points_weight = p.get<float>("points_weight");
    o.points_radius_m = p.get<double>("points_radius_m");
    volume_ = std::make_shared<vdb::TsdfVolume>(o);
    far_.near_m = o.depth_max_m;
    far_.far_m = p.get<double>("stereo_far_m");
    far_.max_voxel_weight = p.get<float>("stereo_max_voxel_weight");
    map_every_ = p.get<int>("map_every");
    update_every_ = p.get<int>("update_every");
    const std::vector<double> pose = p.get<std::vector<double>>("preview_pose");  // 0 or 7: s.check()
    if (pose.size() == 7) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::Quaterniond(pose[6], pose[3], pose[4], pose[5]).normalized().toRotationMatrix();
      T.translation() = Eigen::Vector3d(pose[0], pose[1], pose[2]);
      preview_pose_ = T;
    }
  }

  void process(Context& ctx) override {
    const auto frame = ctx.get(kFrame);
    const auto pose = ctx.get(kPose);
    const auto quality = ctx.get(kQuality);
    const std::uint64_t seq = ctx.header().seq;
    std::optional<Eigen::Isometry3d> T_wc;
    std::string no_pose_reason;
    if (pose_from_truth_) {
      if (frame && frame->T_world_camera_gt) T_wc = *frame->T_world_camera_gt;
      no_pose_reason = "the frame has no ground truth";
    } else if (pose && pose->valid) {
      T_wc = pose->T_world_camera;
    } else {
      no_pose_reason = pose ? "invalid: " + pose->status
                            : std::string(
                                  "none arrived for this seq (it lagged more than the frame queue holds, "
                                  "or its producer skipped the frame)");
    }
    if (T_wc) last_pose_ = T_wc;

    if (frame) {
      ++frames_in_;
      if (!T_wc) {
        ++no_pose_;
        ctx.warn("frame " + std::to_string(seq) + ": no pose (" + no_pose_reason + "), not fused");
      } else if (quality && quality->gated) {
        ++gated_;
      } else {
        vdb::DepthObservation obs{frame->depth,         intrinsics(frame->depth_camera),
                                  frame->color,         intrinsics(frame->color_camera),
                                  frame->T_color_depth, *T_wc,
                                  std::nullopt};
        if (quality) obs.score = quality->score;
        const vdb::IntegrateResult r = volume_->integrate(obs);
        if (!r.integrated) ctx.warn("frame " + std::to_string(seq) + ": " + r.status + ", nothing fused");
        if (r.integrated) poses_.push_back(*T_wc);
      }
    }
    if (const auto pts = ctx.get(kPoints); pts && last_pose_ && !(quality && quality->gated)) {
      std::vector<Eigen::Vector3f> world = pts->points;
      if (pts->frame != "world") {
        const Eigen::Isometry3f T = last_pose_->cast<float>();
        for (auto& q : world) q = T * q;
      }
      volume_->integrate_points(world, pts->colors, last_pose_->translation(),
                                quality ? std::optional<double>(quality->score) : std::nullopt);
    }
    if (const auto st = ctx.get(kStereo)) {
      const vdb::FarFieldObservation ff{st->depth, st->sigma_m, intrinsics(st->camera), st->color,
                                        st->T_world_camera};
      if (const vdb::IntegrateResult r = volume_->integrate_far_field(ff, far_); !r.integrated)
        ctx.warn("stereo depth of keyframe " + std::to_string(st->ref_seq) + ": " + r.status +
                 ", nothing fused");
    }
    ++steps_;
    if (update_every_ > 0 && steps_ % update_every_ == 0) emit_update(ctx);
    if (map_every_ > 0 && steps_ % map_every_ == 0)
      ctx.emit(kMap, std::shared_ptr<const TsdfMap>(std::make_shared<TsdfMap>(snapshot(volume_->clone()))));
  }

  void flush(Context& ctx) override {
    if (no_pose_ > 0)
      ctx.warn(std::to_string(no_pose_) + " of " + std::to_string(frames_in_) +
               " frames had no pose and were not fused");
    if (update_every_ > 0) emit_update(ctx);
    // After flush nothing writes to the volume again: share it instead of copying.
    ctx.emit(kMap, std::shared_ptr<const TsdfMap>(std::make_shared<TsdfMap>(snapshot(volume_))));
    const auto mesh = std::make_shared<TriangleMesh>(to_mesh(volume_->extract_mesh({adaptivity(), 0.0f})));
    ctx.emit(kMesh, std::shared_ptr<const TriangleMesh>(mesh));
    const Params& p = config_.params;
    // Every output is attempted (each write is atomic); every failure is reported.
    std::string errors;
    auto note = [&errors](const std::string& e) { errors += (errors.empty() ? "" : "; ") + e; };
    if (const auto f = p.get<std::string>("vdb_file"); !f.empty()) {
      if (const vdb::IoResult r = volume_->save(config_.output_path(f)); !r.ok) note(r.error);
    }
    if (const auto f = p.get<std::string>("mesh_file"); !f.empty()) {
      if (const io::IoResult r = io::write_ply(config_.output_path(f), *mesh); !r) note(r.error);
    }
    // The files are written even when empty (a user looks for them); the run fails so that
    // an empty map never passes for a result.
    if (frames_in_ > 0 && volume_->stats().frames_integrated == 0) empty_map_ = true;
    if (const auto f = p.get<std::string>("preview_file"); !f.empty() && !empty_map_) {
      vdb::RenderOptions ro;
      ro.width = p.get<int>("preview_width");
      ro.height = p.get<int>("preview_height");
      ro.fov_y_deg = p.get<double>("preview_fov_deg");
      ro.T_world_camera = preview_pose_;
      if (!poses_.empty()) ro.view_hint = poses_[poses_.size() / 2];
      const vdb::RenderResult img = volume_->render(ro);
      std::vector<uchar> png;
      if (!cv::imencode(".png", img.image, png)) {
        note(config_.output_path(f) + ": cannot encode PNG");
      } else if (const io::IoResult r = io::write_file_atomic(
                     config_.output_path(f),
                     std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
                 !r) {
        note(r.error);
      }
    }
    if (empty_map_)
      note("vdb_fusion '" + config_.name + "': the map is empty: none of " + std::to_string(frames_in_) +
           " frames was fused (" + std::to_string(no_pose_) + " without a pose, " + std::to_string(gated_) +
           " gated)");
    if (!errors.empty()) throw DataError(errors);
  }

 private:
  static vdb::Intrinsics intrinsics(const PinholeCamera& c) {
    return {c.width, c.height, c.fx, c.fy, c.cx, c.cy};
  }

  double adaptivity() const { return config_.params.get<double>("mesh_adaptivity"); }

  TsdfMap snapshot(std::shared_ptr<const vdb::TsdfVolume> v) const {
    const vdb::TsdfStats s = v->stats();
    TsdfMap m;
    m.voxel_m = v->options().voxel_m;
    m.truncation_m = v->options().truncation_m;
    m.mode = vdb::fusion_mode_name(v->options().mode);
    m.active_voxels = s.active_voxels;
    m.leaf_count = s.leaf_count;
    m.memory_bytes = static_cast<std::int64_t>(s.memory_bytes);
    m.frames_integrated = s.frames_integrated;
    m.frames_skipped = s.frames_skipped + no_pose_;
    m.frames_gated = gated_;
    m.points_integrated = s.points_integrated;
    m.bbox_min_m = s.bbox_min_m;
    m.bbox_max_m = s.bbox_max_m;
    m.revision = static_cast<std::uint64_t>(s.frames_integrated);
    m.volume = std::move(v);
    return m;
  }

  void emit_update(Context& ctx) {
    const std::vector<Eigen::Vector3i> origins = volume_->take_dirty_blocks();
    if (origins.empty()) return;
    auto u = std::make_shared<MapUpdate>();
    u->voxel_m = volume_->options().voxel_m;
    u->truncation_m = volume_->options().truncation_m;
    u->revision = ++revision_;
    const bool color = volume_->options().color;
    u->blocks.resize(origins.size());
    for (std::size_t i = 0; i < origins.size(); ++i) {
      MapBlock& b = u->blocks[i];
      b.origin = {origins[i].x(), origins[i].y(), origins[i].z()};
      b.tsdf.resize(vdb::TsdfVolume::kLeafVoxels);
      b.weight.resize(vdb::TsdfVolume::kLeafVoxels);
      if (color) b.rgb.resize(3 * vdb::TsdfVolume::kLeafVoxels);
      volume_->read_block(origins[i], b.tsdf.data(), b.weight.data(), color ? b.rgb.data() : nullptr);
      for (int n = 0; n < vdb::TsdfVolume::kLeafVoxels; ++n)
        if (b.weight[n] > 0) b.active_mask[n / 8] |= static_cast<std::uint8_t>(1u << (n % 8));
    }
    ctx.emit(kUpdate, std::shared_ptr<const MapUpdate>(std::move(u)));
  }

  static TriangleMesh to_mesh(vdb::Mesh&& m) {
    TriangleMesh t;
    t.vertices = std::move(m.vertices);
    t.triangles = std::move(m.triangles);
    t.colors = std::move(m.colors);
    return t;
  }

  NodeConfig config_;
  bool pose_from_truth_;
  bool empty_map_ = false;
  std::int64_t frames_in_ = 0;
  std::shared_ptr<vdb::TsdfVolume> volume_;
  int map_every_ = 0, update_every_ = 10;
  std::int64_t steps_ = 0, gated_ = 0, no_pose_ = 0;
  std::uint64_t revision_ = 0;
  std::optional<Eigen::Isometry3d> last_pose_;
  std::optional<Eigen::Isometry3d> preview_pose_;
  vdb::FarFieldOptions far_;
  std::vector<Eigen::Isometry3d> poses_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::VdbFusionNode, "vdb_fusion")
