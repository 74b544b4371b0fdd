// vdb_fusion: fuses RGB-D frames (and optional triangulated points and far-field stereo
// depth) into a sparse OpenVDB TSDF, weighted (Curless & Levoy 1996) or winner-take-all
// by a Quality score (vdb::MapFusion, algo/tsdf); at end of stream (flush: also on
// error and Ctrl-C) writes map.vdb, mesh.ply and preview.png; `frame_stride` fuses every
// n-th frame's depth; `reintegrate: final` fuses the kept frames again at the final poses
// (final_pose: Joins::kAlone, it comes at the producer's end). One instance; TBB's arena.
//   fuse: { type: vdb_fusion, inputs: { frame: camera.frame, pose: trajectory.pose,
//           final_pose: trajectory.final_pose }, params: { reintegrate: final } }
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/tsdf/map_fusion.hpp"

namespace rgbdflow {

class VdbFusionNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "depth (+ colour) frame"};
  static constexpr Input<PoseStamped> kPose{"pose", "T_world_camera of the frame (pose_source: input)", true};
  static constexpr Input<Quality> kQuality{"quality", "per-frame quality score (mode wta)", true};
  static constexpr Input<PointCloud> kPoints{"points", "triangulated points beyond the depth range", true};
  static constexpr Input<StereoDepth> kStereo{"stereo", "far-field depth from colour", true};
  static constexpr Input<PoseStamped> kFinal{"final_pose", "final T_world_camera (reintegrate)", true,
                                             Joins::kAlone};
  static constexpr Output<TsdfMap> kMap{"map", "TSDF map snapshot"};
  static constexpr Output<MapUpdate> kUpdate{"update", "leaf blocks changed since the previous update"};
  static constexpr Output<TriangleMesh> kMesh{"mesh", "mesh of the zero level set (end of stream)"};

  static void describe(NodeSpec& s) {
    using T = vdb::TsdfOptions;
    using F = vdb::MapFusionOptions;
    using W = vdb::MapFileOptions;
    s.doc("Sparse OpenVDB TSDF fusion (weighted or winner-take-all); writes .vdb, mesh, preview")
        .traits(kSink);
    s.input(kFrame).input(kPose).input(kQuality).input(kPoints).output(kMap).output(kUpdate).output(kMesh);
    s.input(kStereo).input(kFinal);
    s.param(&F::pose_source, "pose_source",
            {{"input", vdb::PoseSource::kInput}, {"ground_truth", vdb::PoseSource::kGroundTruth}},
            "a frame's pose: the pose input (frames without one are not fused), or its ground truth");
    s.param(&T::voxel_m, "voxel_m", "voxel edge").range(0.001, 1.0).unit("m");
    s.param(&T::truncation_m, "truncation_m", "TSDF truncation distance").range(0.002, 2.0).unit("m");
    s.param(&T::mode, "mode", {{"weighted", vdb::FusionMode::kWeighted}, {"wta", vdb::FusionMode::kWta}},
            "fusion rule");
    s.param(&T::max_weight, "max_weight", "weight cap").range(1, 1e6);
    s.param(&T::depth_min_m, "depth_min_m", "nearer depth is missing").min(0).unit("m");
    s.param(&T::depth_max_m, "depth_max_m", "farther depth is missing (65535 mm too)").min(0).unit("m");
    s.param(&T::color, "color", "keep a colour grid");
    s.param(&T::weight_falloff, "weight_falloff", "linear weight decay behind the surface (false: constant)");
    s.param(&T::wta_band, "wta_band", "wta: relative score band averaged instead of replaced").range(0, 10);
    s.param(&T::alloc_stride_px, "alloc_stride_px", "allocate from every n-th pixel").range(1, 16).unit("px");
    s.param(&T::points_weight, "points_weight", "observation weight of a triangulated point").range(0, 1e3);
    s.param(&T::points_radius_m, "points_radius_m", "radius about a point's ray").range(0, 1).unit("m");
    s.param(&F::stereo_far_m, "stereo_far_m", "stereo: farther depth is not fused").min(0).unit("m");
    s.param(&F::stereo_max_voxel_weight, "stereo_max_voxel_weight", "stereo: heavier voxels are kept").min(0);
    s.param(&F::frame_stride, "frame_stride", "fuse every n-th frame (seq % n == 0)")
        .range(1, 1000)
        .unit("frames");
    s.param(&F::map_every, "map_every", "frames between TsdfMap snapshots (copies); 0 = at the end").min(0);
    s.param(&F::update_every, "update_every", "frames between MapUpdate messages; 0 = never").min(0);
    using D = vdb::DepthStorage;
    using C = vdb::ColorStorage;
    s.param(&F::reintegrate, "reintegrate",
            {{"off", vdb::Reintegrate::kOff}, {"final", vdb::Reintegrate::kFinal}},
            "final: keep the fused frames, fuse them again at their final poses at end of stream");
    s.param(&F::reintegrate_budget_mb, "reintegrate_budget_mb", "kept frames at most").min(0).unit("MB");
    s.param(&F::reintegrate_depth, "reintegrate_depth",
            {{"zstd", D::kZstd}, {"jpegls", D::kJpegLs}, {"png", D::kPng}, {"raw", D::kRaw}}, "kept depth");
    s.param(&F::reintegrate_color, "reintegrate_color",
            {{"jpeg", C::kJpeg}, {"png", C::kPng}, {"raw", C::kRaw}, {"none", C::kNone}}, "kept colour");
    s.param(&W::vdb_file, "vdb_file", "OpenVDB file (\"\" = none; relative: output directory)");
    s.param(&W::mesh_file, "mesh_file", "binary PLY mesh (\"\" = none)");
    s.param(&W::preview_file, "preview_file", "ray-cast preview picture (\"\" = none)");
    s.param(&W::mesh_adaptivity, "mesh_adaptivity", "volumeToMesh adaptivity").range(0, 1);
    s.param(&W::preview_width, "preview_width", "preview width").range(16, 8192).unit("px");
    s.param(&W::preview_height, "preview_height", "preview height").range(16, 8192).unit("px");
    s.param(&W::preview_fov_deg, "preview_fov_deg", "preview vertical view angle").range(5, 170).unit("deg");
    s.param(&W::preview_pose, "preview_pose", "preview T_world_camera: tx ty tz qx qy qz qw; [] = automatic");
    s.check([](const NodeConfig& c, ParamErrors& e) {
      const vdb::FusionInputs in{c.connected(kPose), c.connected(kFinal)};
      for (const auto& [param, message] :
           vdb::check_options(c.params.bind<T>(), c.params.bind<F>(), c.params.bind<W>(), in))
        e.error(param, message);
    });
  }

  explicit VdbFusionNode(const NodeConfig& c)
      : config_(c),
        files_(c.params.bind<vdb::MapFileOptions>()),
        fusion_(c.params.bind<vdb::TsdfOptions>(), c.params.bind<vdb::MapFusionOptions>()) {}

  void process(Context& ctx) override {
    const vdb::StepResult r =
        fusion_.step({ctx.header().seq, ctx.get(kFrame).get(), ctx.get(kPose).get(), ctx.get(kQuality).get(),
                      ctx.get(kPoints).get(), ctx.get(kStereo).get(), ctx.get(kFinal).get()});
    for (const std::string& w : r.warnings) ctx.warn(w);
    if (r.update) ctx.emit(kUpdate, r.update);
    if (r.map) ctx.emit(kMap, r.map);
  }

  void flush(Context& ctx) override {
    const vdb::FinishResult r = fusion_.finish(files_.mesh_adaptivity);
    for (const std::string& w : r.warnings) ctx.warn(w);
    if (r.update) ctx.emit(kUpdate, r.update);
    ctx.emit(kMap, r.map);
    ctx.emit(kMesh, r.mesh);
    std::string errors =
        fusion_.write_files(files_, *r.mesh, [this](const std::string& p) { return config_.output_path(p); });
    if (const std::string e = fusion_.empty_map_error(); !e.empty())
      errors += (errors.empty() ? "" : "; ") + ("vdb_fusion '" + config_.name + "': " + e);
    if (!errors.empty()) throw DataError(errors);
  }

 private:
  NodeConfig config_;
  vdb::MapFileOptions files_;
  vdb::MapFusion fusion_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::VdbFusionNode, "vdb_fusion")
