// Streams -> eq. 11 poses and the output clouds (see trajectory_builder.hpp).
#include "rgbdflow/trajectory/trajectory_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>

namespace rgbdflow::mapping {

namespace {

std::string json_string(const std::string& v) {
  std::string out = "\"";
  for (const char c : v) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string json_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

Report trajectory_report(const FinalReport& f, const AbsoluteTrajectory& t) {
  Report r;
  r.name = "trajectory";
  std::string refusals, loops;
  for (const auto& why : f.refusals) refusals += (refusals.empty() ? "" : ", ") + json_string(why);
  for (const auto& l : f.loops) loops += (loops.empty() ? "" : ", ") + json_string(l);
  r.json = "{\"pose_graph\": " + std::string(f.graph ? "true" : "false") +
           ", \"vertices\": " + std::to_string(f.vertices) +
           ", \"colour_edges_used\": " + std::to_string(f.colour_edges_used) +
           ", \"colour_edges_refused\": " + std::to_string(f.colour_edges_refused) +
           ", \"chains_refused\": " + std::to_string(f.chains_refused) +
           ", \"loop_edges\": " + std::to_string(f.loop_edges) +
           ", \"loop_edges_refused\": " + std::to_string(f.loop_edges_refused) +
           ", \"feature_edges\": " + std::to_string(f.feature_edges) +
           ", \"feature_edges_refused\": " + std::to_string(f.feature_edges_refused) +
           ", \"feature_edges_depth_observed\": " + std::to_string(f.feature_edges_depth_observed) +
           ", \"depth_weak_alignments\": " + std::to_string(f.depth_weak_alignments) +
           ", \"depth_weakest_share\": " + json_number(f.depth_weakest_share) + ", \"loops\": [" + loops +
           "]" + ", \"streaming_solves\": " + std::to_string(t.streaming_solves()) +
           ", \"lag_releases\": " + std::to_string(t.lag_releases()) + ", \"refusals\": [" + refusals +
           "], \"gt_edge_errors\": " + json_string(f.gt_summary()) +
           ", \"summary\": " + json_string(f.summary()) + "}\n";
  r.markdown = "# Trajectory\n\n" + f.summary() + "\n\nStreaming: " + std::to_string(t.streaming_solves()) +
               " pose-graph solves, " + std::to_string(t.lag_releases()) +
               " frames released by max_lag_frames before the colour chain answered.\n";
  if (!f.refusals.empty()) r.markdown += "\nRefused by the depth consistency gate:\n\n";
  for (const auto& why : f.refusals) r.markdown += "- " + why + "\n";
  if (!f.loops.empty()) r.markdown += "\nLoop edges:\n\n";
  for (const auto& l : f.loops) r.markdown += "- " + l + "\n";
  return r;
}

std::vector<std::string> trajectory_warnings(const FinalReport& f, const AbsoluteTrajectory& t) {
  std::vector<std::string> out = f.refusals;
  if (f.graph && !f.result.solved) out.push_back(f.summary());
  if (f.colour_rotations_from_gt > 0)
    out.push_back("diagnostic_gt_colour_rotation: " + std::to_string(f.colour_rotations_from_gt) +
                  " colour edge rotations of the final graph taken from the ground truth");
  if (t.lag_releases() > 0)
    out.push_back(std::to_string(t.lag_releases()) +
                  " streaming poses released by max_lag_frames before the colour chain answered");
  return out;
}

TrajectoryBuilder::TrajectoryBuilder(const TrajectoryOptions& trajectory, const CloudOptions& cloud)
    : options_(trajectory),
      traj_(trajectory),
      cloud_(cloud),
      sfm_cloud_(cloud.cloud_voxel_m),
      depth_cloud_(cloud.cloud_voxel_m) {}

void TrajectoryBuilder::add_frame(std::uint64_t seq, std::shared_ptr<const RgbdFrame> f) {
  traj_.set_camera_offset(f->T_color_depth);  // SFM tracks the colour camera
  if (f->T_world_camera_gt) traj_.add_ground_truth(seq, *f->T_world_camera_gt);
  T_color_depth_ = f->T_color_depth;
  have_extrinsics_ = true;
  if (const auto done = emitted_.find(seq); done != emitted_.end())
    place(seq, *f, done->second);  // its pose left already
  else
    frames_[seq] = std::move(f);
}

void TrajectoryBuilder::place(std::uint64_t seq, const RgbdFrame& f,
                              const Eigen::Isometry3d& T_world_camera) {
  if (cloud_.streaming_cloud || options_.final_mode != TrajectoryOptions::Final::kPoseGraph)
    add_depth(f, T_world_camera, depth_cloud_);
  add_to_submap(seq, f);
}

void TrajectoryBuilder::add_depth_pose(std::uint64_t seq, double stamp_s, const Eigen::Isometry3d& T) {
  if (!first_seq_ || seq < *first_seq_) first_seq_ = seq;
  traj_.add_depth_pose(seq, stamp_s, T);
}

// The frame's depth into the submap of its block, in the frame of the block's first
// frame by the tracked motion (both depth poses have arrived: the frame's pose left).
void TrajectoryBuilder::add_to_submap(std::uint64_t seq, const RgbdFrame& f) {
  if (options_.final_mode != TrajectoryOptions::Final::kPoseGraph || !first_seq_) return;
  const auto every = static_cast<std::uint64_t>(std::max(1, options_.graph_keyframe_frames));
  const std::uint64_t anchor = seq - (seq - *first_seq_) % every;
  const auto D_anchor = traj_.depth_pose(anchor), D_i = traj_.depth_pose(seq);
  if (!D_anchor || !D_i) return;
  auto it = submaps_.try_emplace(anchor, cloud_.cloud_voxel_m).first;
  add_depth(f, D_anchor->inverse() * *D_i, it->second.open);
  // Blocks two or more before this one are complete (a frame of theirs that still
  // arrives is kept too): their voxels' means replace the hash.
  if (anchor < *first_seq_ + every) return;
  const std::uint64_t upto = anchor - every;
  if (upto <= kept_upto_) return;
  for (auto b = submaps_.lower_bound(kept_upto_); b != submaps_.end() && b->first < upto; ++b)
    keep_means(b->second);
  kept_upto_ = upto;
}

void TrajectoryBuilder::keep_means(Submap& s) const {
  if (s.open.size() == 0) return;
  if (s.xyz.empty()) {
    s.open.points(s.xyz, s.rgb);
  } else {
    std::vector<Eigen::Vector3f> xyz;
    std::vector<std::array<std::uint8_t, 3>> rgb;
    s.open.points(xyz, rgb);
    s.xyz.insert(s.xyz.end(), xyz.begin(), xyz.end());
    s.rgb.insert(s.rgb.end(), rgb.begin(), rgb.end());
  }
  s.open = VoxelCloud(cloud_.cloud_voxel_m);
}

std::vector<TrajectorySample> TrajectoryBuilder::finish(FinalReport* report) {
  std::vector<TrajectorySample> out = traj_.recompose_final(report);
  if (options_.final_mode == TrajectoryOptions::Final::kPoseGraph)
    for (const auto& s : out) final_[s.seq] = s.T_world_camera;
  return out;
}

void TrajectoryBuilder::add_tie_points(std::uint64_t seq, const TiePoints& t) {
  // The chain's origin keyframe is the colour camera of its first keyframe.
  if (chains_.insert(t.sfm_frame).second) {
    origin_[t.sfm_frame] = t.ref_seq;
    if (!traj_.has_keyframe(t.ref_seq))
      traj_.add_keyframe(t.ref_seq, Eigen::Isometry3d::Identity(), t.sfm_frame);
  }
  traj_.add_keyframe(t.cur_seq, t.T_sfm_cur, t.sfm_frame);
  chain_of_[seq] = t.sfm_frame;
  tie_seqs_.insert(seq);
  auto& far = far_points_[t.sfm_frame];
  far.insert(far.end(), t.sfm_only.begin(), t.sfm_only.end());
}

void TrajectoryBuilder::add_registration(std::uint64_t seq, const Registration& r) { pending_reg_[seq] = r; }

void TrajectoryBuilder::resolve_registrations(bool flush) {
  // In seq order, each once its tie points (and, when valid, its chain origin's depth
  // pose) are in: the streaming trajectory uses the answers in that order.
  for (auto it = pending_reg_.begin(); it != pending_reg_.end();) {
    const auto chain = chain_of_.find(it->first);
    if (chain == chain_of_.end()) break;  // its tie points have not arrived yet
    if (!it->second.valid) {
      traj_.add_answer(it->first);
      resolved_upto_ = it->first;
      it = pending_reg_.erase(it);
      continue;
    }
    // besl registers into the chain's metric frame (colour camera of its first keyframe);
    // the world pose of that keyframe comes from the depth trajectory.
    const auto origin_pose = traj_.depth_pose(origin_.at(chain->second));
    if (!origin_pose) break;                                 // the origin's depth pose has not arrived yet
    if (wait_frames_ && !have_extrinsics_ && !flush) break;  // nor a frame with the extrinsics
    SfmToWorld s;
    s.T_world_sfm = *origin_pose * T_color_depth_.inverse() * it->second.T_depth_sfm;
    s.scale_xyz = Eigen::Vector3d::Constant(it->second.scale);
    traj_.set_registration(it->first, chain->second, s);
    resolved_upto_ = it->first;
    it = pending_reg_.erase(it);
  }
  // Answered up to: the colour chain has passed the frame, and the first keyframe pair
  // after the last resolved registration (its registration still to come) lies beyond.
  // Answers come in seq order, so a pair skipped before a later answer is answered too.
  std::int64_t answered = tie_complete_;
  const auto open = resolved_upto_ ? tie_seqs_.upper_bound(*resolved_upto_) : tie_seqs_.begin();
  if (open != tie_seqs_.end()) answered = std::min(answered, static_cast<std::int64_t>(*open) - 1);
  traj_.set_answered_upto(answered);
}

std::vector<TrajectorySample> TrajectoryBuilder::take_ready(bool flush) {
  resolve_registrations(flush);
  std::vector<TrajectorySample> ready = traj_.take_ready(flush);
  for (const auto& s : ready) {
    if (const auto f = frames_.find(s.seq); f != frames_.end()) {
      place(s.seq, *f->second, s.T_world_camera);
      frames_.erase(frames_.begin(), std::next(f));
    }
    emitted_[s.seq] = s.T_world_camera;
  }
  return ready;
}

PointCloud TrajectoryBuilder::sfm_points() {
  PointCloud sfm;
  for (const auto& [chain, pts] : far_points_) {
    const SfmToWorld* s = traj_.registration(chain);
    if (!s) continue;
    for (const auto& p : pts) sfm_cloud_.add(s->point(p));
  }
  sfm_cloud_.points(sfm.points, sfm.colors);
  sfm.colors.clear();
  return sfm;
}

PointCloud TrajectoryBuilder::depth_points() const {
  PointCloud depth;
  if (final_.empty()) {
    depth_cloud_.points(depth.points, depth.colors);
    return depth;
  }
  VoxelCloud moved(cloud_.cloud_voxel_m);
  std::vector<Eigen::Vector3f> xyz;
  std::vector<std::array<std::uint8_t, 3>> rgb;
  for (const auto& [anchor, block] : submaps_) {
    const auto T = final_.find(anchor);
    if (T == final_.end()) continue;
    for (std::size_t i = 0; i < block.xyz.size(); ++i)
      moved.add(T->second * block.xyz[i].cast<double>(), &block.rgb[i]);
    block.open.points(xyz, rgb);
    for (std::size_t i = 0; i < xyz.size(); ++i) moved.add(T->second * xyz[i].cast<double>(), &rgb[i]);
  }
  moved.points(depth.points, depth.colors);
  return depth;
}

// Eq. 1 back-projection of a subsampled depth image, eq. 2 into the world.
void TrajectoryBuilder::add_depth(const RgbdFrame& f, const Eigen::Isometry3d& T_world_camera,
                                  VoxelCloud& cloud) const {
  if (f.depth.empty() || f.depth.type() != CV_32FC1) return;
  const bool has_colour = !f.color.empty() && f.color.type() == CV_8UC3;
  const int stride = cloud_.depth_stride;
  for (int v = 0; v < f.depth.rows; v += stride) {
    const float* row = f.depth.ptr<float>(v);
    for (int u = 0; u < f.depth.cols; u += stride) {
      const double z = row[u];
      if (!(z > 0) || z > cloud_.depth_max_m) continue;
      const Eigen::Vector3d p = f.depth_camera.back_project(u, v, z);
      std::array<std::uint8_t, 3> rgb{128, 128, 128};
      if (has_colour) {
        const Eigen::Vector3d pc = f.T_color_depth * p;
        if (pc.z() > 0) {
          const Eigen::Vector2d px = f.color_camera.project(pc);
          const int cu = static_cast<int>(std::lround(px.x())), cv = static_cast<int>(std::lround(px.y()));
          if (cu >= 0 && cv >= 0 && cu < f.color.cols && cv < f.color.rows) {
            const cv::Vec3b bgr = f.color.at<cv::Vec3b>(cv, cu);
            rgb = {bgr[2], bgr[1], bgr[0]};
          }
        }
      }
      cloud.add(T_world_camera * p, &rgb);
    }
  }
}

}  // namespace rgbdflow::mapping
