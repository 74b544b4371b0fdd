// MapFusion: one stream fused into a TsdfVolume (see map_fusion.hpp).
#include "rgbdflow/tsdf/map_fusion.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string_view>
#include <utility>

#include <opencv2/imgcodecs.hpp>

#include "rgbdflow/io/atomic_file.hpp"
#include "rgbdflow/io/ply.hpp"

namespace rgbdflow::vdb {

namespace {

FrameStoreOptions store_options(const MapFusionOptions& o) {
  FrameStoreOptions s;
  s.budget_bytes = static_cast<std::int64_t>(o.reintegrate_budget_mb * 1024 * 1024);
  s.depth = o.reintegrate_depth;
  s.color = o.reintegrate_color;
  return s;
}

/// CPU time of the calling thread [ms] (keeping a frame runs on it alone).
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

std::string mb(double bytes) {
  char buf[32];
  const double m = bytes / (1024.0 * 1024.0);
  std::snprintf(buf, sizeof buf, m >= 10 ? "%.0f MB" : "%.2f MB", m);
  return buf;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> check_options(const TsdfOptions& tsdf,
                                                               const MapFusionOptions& fusion,
                                                               const MapFileOptions& files,
                                                               const FusionInputs& in) {
  std::vector<std::pair<std::string, std::string>> e;
  if (const auto n = files.preview_pose.size(); n != 0 && n != 7)
    e.emplace_back("preview_pose",
                   "expected 0 or 7 numbers (tx ty tz qx qy qz qw), got " + std::to_string(n));
  if (fusion.pose_source == PoseSource::kInput && !in.pose)
    e.emplace_back(
        "pose_source",
        "'input' needs input 'pose' connected (connect it, or set pose_source: ground_truth to fuse "
        "at the frames' true poses)");
  const bool on = fusion.reintegrate == Reintegrate::kFinal;
  if (on && !in.final_pose)
    e.emplace_back(
        "reintegrate",
        "'final' needs input 'final_pose' connected (the final poses, e.g. trajectory.final_pose)");
  if (on && tsdf.depth_max_m > kStoreDepthMaxM) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "reintegrate: final keeps depth up to %.1f m (16 bits of 0.2 mm); got %.1f m",
                  kStoreDepthMaxM, tsdf.depth_max_m);
    e.emplace_back("depth_max_m", buf);
  }
  return e;
}

MapFusion::MapFusion(const TsdfOptions& tsdf, const MapFusionOptions& options)
    : opt_(options), volume_(std::make_shared<TsdfVolume>(tsdf)), store_(store_options(options)) {
  far_.near_m = tsdf.depth_max_m;
  far_.far_m = opt_.stereo_far_m;
  far_.max_voxel_weight = opt_.stereo_max_voxel_weight;
}

StepResult MapFusion::step(const FusionStep& in) {
  StepResult out;
  if (const PoseStamped* f = in.final_pose) {
    if (opt_.reintegrate == Reintegrate::kOff) {
      ++unused_final_;
    } else if (f->valid) {
      final_[in.seq] = f->T_world_camera;
    } else {
      ++invalid_final_;
    }
  }
  const bool keep = opt_.reintegrate == Reintegrate::kFinal;
  // Frames off the stride bring their pose and points only.
  const RgbdFrame* frame =
      opt_.frame_stride <= 1 || in.seq % static_cast<std::uint64_t>(opt_.frame_stride) == 0 ? in.frame
                                                                                            : nullptr;
  std::optional<Eigen::Isometry3d> T_wc;
  std::string no_pose_reason;
  if (opt_.pose_source == PoseSource::kGroundTruth) {
    if (frame && frame->T_world_camera_gt) T_wc = *frame->T_world_camera_gt;
    no_pose_reason = "the frame has no ground truth";
  } else if (in.pose && in.pose->valid) {
    T_wc = in.pose->T_world_camera;
  } else {
    no_pose_reason = in.pose ? "invalid: " + in.pose->status
                             : std::string(
                                   "none arrived for this seq (it lagged more than the frame queue holds, "
                                   "or its producer skipped the frame)");
  }
  if (T_wc) {
    last_pose_ = T_wc;
    last_pose_seq_ = in.seq;
    if (keep) streaming_[in.seq] = *T_wc;
  }
  const bool gated = in.quality && in.quality->gated;
  const std::string seq = std::to_string(in.seq);

  if (frame) {
    ++frames_in_;
    if (!T_wc) {
      ++no_pose_;
      out.warnings.push_back("frame " + seq + ": no pose (" + no_pose_reason + "), not fused");
    } else if (gated) {
      ++gated_;
    } else {
      DepthObservation obs{frame->depth,        frame->depth_camera,  frame->color,
                           frame->color_camera, frame->T_color_depth, *T_wc,
                           std::nullopt};
      if (in.quality) obs.score = in.quality->score;
      const IntegrateResult r = volume_->integrate(obs);
      if (!r.integrated) out.warnings.push_back("frame " + seq + ": " + r.status + ", nothing fused");
      if (r.integrated) poses_.push_back(*T_wc);
      const double t_keep = thread_cpu_ms();
      const bool kept = !(r.integrated && keep) || store_.add(in.seq, obs);
      store_ms_ += thread_cpu_ms() - t_keep;
      if (!kept) kept_far_.clear();  // let go with the frames
      if (!kept && store_.refused() == 1)
        out.warnings.push_back("frame " + seq + ": the kept frames exceed reintegrate_budget_mb (" +
                               mb(static_cast<double>(store_.options().budget_bytes)) + " after " +
                               std::to_string(store_.released()) +
                               " frames): they are let go, the map will not be re-integrated at the final "
                               "poses and stays the streaming one");
    }
  }
  if (in.points && last_pose_ && !gated) {
    std::vector<Eigen::Vector3f> world = in.points->points;
    if (in.points->frame != "world") {
      const Eigen::Isometry3f T = last_pose_->cast<float>();
      for (auto& q : world) q = T * q;
    }
    const std::optional<double> score = in.quality ? std::optional<double>(in.quality->score) : std::nullopt;
    volume_->integrate_points(world, in.points->colors, last_pose_->translation(), score);
    if (keep)
      kept_points_.push_back({in.points->points, in.points->colors, in.points->frame == "world",
                              last_pose_seq_, *last_pose_, score});
  }
  if (const StereoDepth* st = in.stereo) {
    const FarFieldObservation ff{st->depth, st->sigma_m, st->camera, st->color, st->T_world_camera};
    const IntegrateResult r = volume_->integrate_far_field(ff, far_);
    if (r.integrated && keep) {
      KeptFarField k{st->ref_seq,       st->depth.clone(), st->sigma_m.clone(),
                     st->color.clone(), st->camera,        st->T_world_camera};
      const auto bytes = [](const cv::Mat& m) { return static_cast<std::int64_t>(m.total() * m.elemSize()); };
      if (store_.charge(bytes(k.depth) + bytes(k.sigma_m) + bytes(k.color))) {
        kept_far_.push_back(std::move(k));
      } else {
        kept_far_.clear();
        if (store_.refused() == 1)
          out.warnings.push_back(
              "stereo depth of keyframe " + std::to_string(st->ref_seq) +
              ": the kept frames exceed reintegrate_budget_mb (" +
              mb(static_cast<double>(store_.options().budget_bytes)) +
              "): they are let go, the map will not be re-integrated at the final poses and "
              "stays the streaming one");
      }
    }
    if (!r.integrated)
      out.warnings.push_back("stereo depth of keyframe " + std::to_string(st->ref_seq) + ": " + r.status +
                             ", nothing fused");
  }
  ++steps_;
  if (opt_.update_every > 0 && steps_ % opt_.update_every == 0) out.update = take_update();
  if (opt_.map_every > 0 && steps_ % opt_.map_every == 0)
    out.map = std::make_shared<TsdfMap>(snapshot(volume_->clone()));
  return out;
}

FinishResult MapFusion::finish(double mesh_adaptivity) {
  FinishResult out;
  if (no_pose_ > 0)
    out.warnings.push_back(std::to_string(no_pose_) + " of " + std::to_string(frames_in_) +
                           " frames had no pose and were not fused");
  if (opt_.reintegrate == Reintegrate::kFinal) reintegrate(out.warnings);
  if (unused_final_ > 0)
    out.warnings.push_back(
        std::to_string(unused_final_) +
        " final poses arrived and were not used (reintegrate: off): the map is fused at the "
        "streaming poses");
  if (opt_.update_every > 0) out.update = take_update();
  // Nothing writes to the volume again: share it instead of copying.
  out.map = std::make_shared<TsdfMap>(snapshot(volume_));
  Mesh m = volume_->extract_mesh({mesh_adaptivity, 0.0f});
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->vertices = std::move(m.vertices);
  mesh->triangles = std::move(m.triangles);
  mesh->colors = std::move(m.colors);
  out.mesh = std::move(mesh);
  return out;
}

std::string MapFusion::empty_map_error() const {
  if (frames_in_ == 0 || volume_->stats().frames_integrated > 0) return {};
  return "the map is empty: none of " + std::to_string(frames_in_) + " frames was fused (" +
         std::to_string(no_pose_) + " without a pose, " + std::to_string(gated_) + " gated)";
}

std::string MapFusion::write_files(const MapFileOptions& files, const TriangleMesh& mesh,
                                   const std::function<std::string(const std::string&)>& resolve_path) const {
  std::string errors;
  auto note = [&errors](const std::string& e) { errors += (errors.empty() ? "" : "; ") + e; };
  if (!files.vdb_file.empty()) {
    if (const IoResult r = volume_->save(resolve_path(files.vdb_file)); !r.ok) note(r.error);
  }
  if (!files.mesh_file.empty()) {
    if (const io::IoResult r = io::write_ply(resolve_path(files.mesh_file), mesh); !r) note(r.error);
  }
  // The other files are written even when the map is empty (a user looks for them).
  if (files.preview_file.empty() || !empty_map_error().empty()) return errors;
  RenderOptions ro;
  ro.width = files.preview_width;
  ro.height = files.preview_height;
  ro.fov_y_deg = files.preview_fov_deg;
  if (const std::vector<double>& p = files.preview_pose; p.size() == 7) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(p[6], p[3], p[4], p[5]).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
    ro.T_world_camera = T;
  } else if (!p.empty()) {
    note("preview_pose: expected 0 or 7 numbers (tx ty tz qx qy qz qw), got " + std::to_string(p.size()));
    return errors;
  }
  if (!poses_.empty()) ro.view_hint = poses_[poses_.size() / 2];
  const RenderResult img = volume_->render(ro);
  const std::string path = resolve_path(files.preview_file);
  std::vector<uchar> png;
  if (!cv::imencode(".png", img.image, png)) {
    note(path + ": cannot encode PNG");
  } else if (const io::IoResult r = io::write_file_atomic(
                 path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
             !r) {
    note(r.error);
  }
  return errors;
}

void MapFusion::reintegrate(std::vector<std::string>& warnings) {
  const std::string kept = std::to_string(store_.size()) + " kept frames";
  if (invalid_final_ > 0)
    warnings.push_back(std::to_string(invalid_final_) + " final poses were invalid (not used)");
  if (store_.overflowed()) {
    const double per_frame = static_cast<double>(store_.bytes_at_overflow()) /
                             static_cast<double>(std::max<std::int64_t>(1, store_.released()));
    warnings.push_back("re-integration did not run: " + std::to_string(store_.released() + store_.refused()) +
                       " fused frames took more than reintegrate_budget_mb (" +
                       mb(static_cast<double>(store_.options().budget_bytes)) + ", about " +
                       mb(per_frame * static_cast<double>(store_.released() + store_.refused())) +
                       " needed); the map is the streaming one");
    return;
  }
  if (store_.size() == 0) return;
  if (final_.empty()) {
    warnings.push_back("re-integration did not run: no final pose arrived for the " + kept +
                       " (is final_pose connected to a producer that emits one per frame?); the map is the "
                       "streaming one");
    return;
  }
  std::size_t with_final = 0;
  for (std::size_t i = 0; i < store_.size(); ++i) with_final += final_.count(store_.seq(i));
  if (with_final == 0) {
    warnings.push_back("re-integration did not run: none of the " + kept + " has a final pose (" +
                       std::to_string(final_.size()) +
                       " final poses arrived, for other frames); the map is the "
                       "streaming one");
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto fresh = std::make_shared<TsdfVolume>(volume_->options());
  std::vector<Eigen::Isometry3d> poses;
  std::vector<std::uint64_t> missing;
  for (std::size_t i = 0; i < store_.size(); ++i) {
    const auto f = final_.find(store_.seq(i));
    if (f == final_.end()) {
      missing.push_back(store_.seq(i));
      continue;
    }
    if (fresh->integrate(store_.observation(i, f->second)).integrated) poses.push_back(f->second);
  }
  for (const KeptPoints& k : kept_points_) {
    // World points as they came; camera-frame points at the final pose of their frame.
    const auto f = final_.find(k.pose_seq);
    const Eigen::Isometry3d T = k.world || f == final_.end() ? k.T_world_camera : f->second;
    std::vector<Eigen::Vector3f> world = k.points;
    if (!k.world)
      for (auto& q : world) q = T.cast<float>() * q;
    fresh->integrate_points(world, k.colors, T.translation(), k.score);
  }
  // Far-field depth after the sensor's frames (it never overrides them), moved by the
  // correction of its keyframe.
  std::int64_t far_missing = 0;
  for (const KeptFarField& k : kept_far_) {
    const auto f = final_.find(k.ref_seq);
    const auto st = streaming_.find(k.ref_seq);
    if (f == final_.end() || st == streaming_.end()) {
      ++far_missing;
      continue;
    }
    const Eigen::Isometry3d T = f->second * st->second.inverse() * k.T_world_camera;
    fresh->integrate_far_field({k.depth, k.sigma_m, k.camera, k.color, T}, far_);
  }
  reintegrate_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  no_final_ = static_cast<std::int64_t>(missing.size());
  if (!missing.empty())
    warnings.push_back(std::to_string(missing.size()) + " of the " + kept +
                       " had no final pose (first: frame " + std::to_string(missing.front()) +
                       "): not in the re-integrated map");
  if (far_missing > 0)
    warnings.push_back(
        std::to_string(far_missing) + " of " + std::to_string(kept_far_.size()) +
        " far-field (stereo) depth maps belong to a keyframe without a streaming and a final pose: "
        "not in the re-integrated map");
  reintegrated_ = static_cast<std::int64_t>(poses.size());
  volume_ = std::move(fresh);
  poses_ = std::move(poses);
  full_update_ = true;
}

TsdfMap MapFusion::snapshot(std::shared_ptr<const TsdfVolume> v) const {
  const TsdfStats s = v->stats();
  TsdfMap m;
  m.voxel_m = v->options().voxel_m;
  m.truncation_m = v->options().truncation_m;
  m.mode = fusion_mode_name(v->options().mode);
  m.active_voxels = s.active_voxels;
  m.leaf_count = s.leaf_count;
  m.memory_bytes = static_cast<std::int64_t>(s.memory_bytes);
  m.frames_integrated = s.frames_integrated;
  m.frames_skipped = s.frames_skipped + no_pose_ + no_final_;
  m.frames_gated = gated_;
  m.points_integrated = s.points_integrated;
  m.bbox_min_m = s.bbox_min_m;
  m.bbox_max_m = s.bbox_max_m;
  m.revision = static_cast<std::uint64_t>(s.frames_integrated);
  m.frames_reintegrated = reintegrated_;
  m.reintegrate_ms = reintegrate_ms_;
  m.store_bytes = store_.bytes();
  m.store_ms = store_ms_;
  m.volume = std::move(v);
  return m;
}

std::shared_ptr<const MapUpdate> MapFusion::take_update() {
  const std::vector<Eigen::Vector3i> origins = volume_->take_dirty_blocks();
  if (origins.empty()) return nullptr;
  auto u = std::make_shared<MapUpdate>();
  u->voxel_m = volume_->options().voxel_m;
  u->truncation_m = volume_->options().truncation_m;
  u->revision = ++revision_;
  u->full = std::exchange(full_update_, false);
  const bool color = volume_->options().color;
  u->blocks.resize(origins.size());
  for (std::size_t i = 0; i < origins.size(); ++i) {
    MapBlock& b = u->blocks[i];
    b.origin = {origins[i].x(), origins[i].y(), origins[i].z()};
    b.tsdf.resize(TsdfVolume::kLeafVoxels);
    b.weight.resize(TsdfVolume::kLeafVoxels);
    if (color) b.rgb.resize(3 * TsdfVolume::kLeafVoxels);
    volume_->read_block(origins[i], b.tsdf.data(), b.weight.data(), color ? b.rgb.data() : nullptr);
    for (int n = 0; n < TsdfVolume::kLeafVoxels; ++n)
      if (b.weight[n] > 0) b.active_mask[n / 8] |= static_cast<std::uint8_t>(1u << (n % 8));
  }
  return u;
}

}  // namespace rgbdflow::vdb
