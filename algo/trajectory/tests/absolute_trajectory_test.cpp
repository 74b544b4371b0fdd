// Eq. 11 composition: keyframe SFM poses through a known similarity + ICP motion
// reproduce the ground-truth trajectory; readiness and ordering of the stream.
#include "rgbdflow/trajectory/absolute_trajectory.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace rgbdflow::mapping {
namespace {

Eigen::Isometry3d gt_pose(int i) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(0.02 * i, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(0.01 * std::sin(0.3 * i), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.05 * i, 0.01 * std::sin(0.2 * i), 0.03 * i);
  return t;
}

// Streaming by eq. 11 (the tests of the composition itself; the pose graph has its own).
TrajectoryOptions eq11_streaming() {
  TrajectoryOptions o;
  o.streaming = TrajectoryOptions::Streaming::kEq11;
  return o;
}

struct World {
  SfmToWorld s;
  World() {
    s.T_world_sfm.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    s.T_world_sfm.translation() = Eigen::Vector3d(0.3, -0.2, 1.0);
    s.scale_xyz.setConstant(2.5);
  }
  // The SFM pose of a camera whose world pose is T (inverse of eq. 11).
  [[nodiscard]] Eigen::Isometry3d sfm_pose(const Eigen::Isometry3d& T) const {
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = s.T_world_sfm.linear().transpose() * T.linear();
    out.translation() = (s.T_world_sfm.inverse() * T.translation()) / s.scale_xyz.x();
    return out;
  }
};

TEST(Trajectory, Eq11ReproducesGroundTruth) {
  const World w;
  AbsoluteTrajectory traj(eq11_streaming());
  for (int i = 0; i < 40; ++i) {
    traj.add_depth_pose(static_cast<std::uint64_t>(i), 0.1 * i, gt_pose(i));
    if (i % 5 == 0) traj.add_keyframe(static_cast<std::uint64_t>(i), w.sfm_pose(gt_pose(i)), "sfm/0");
  }
  traj.set_registration(39, "sfm/0", w.s);
  const auto out = traj.take_ready();
  ASSERT_EQ(out.size(), 40u);
  for (const auto& s : out) {
    EXPECT_LT((s.T_world_camera.matrix() - gt_pose(static_cast<int>(s.seq)).matrix()).norm(), 1e-9) << s.seq;
    EXPECT_EQ(s.source.rfind("sfm:", 0), 0u);
  }
}

TEST(Trajectory, KeyframesRemoveDepthDrift) {
  const World w;
  AbsoluteTrajectory traj(eq11_streaming());
  Eigen::Isometry3d drift = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.translation() = Eigen::Vector3d(0.002, 0, 0.001);
  for (int i = 0; i < 30; ++i) {
    traj.add_depth_pose(static_cast<std::uint64_t>(i), 0, drift * gt_pose(i));
    drift = step * drift;
    if (i % 10 == 0) traj.add_keyframe(static_cast<std::uint64_t>(i), w.sfm_pose(gt_pose(i)), "sfm/0");
  }
  traj.set_registration(29, "sfm/0", w.s);
  const auto out = traj.take_ready();
  ASSERT_EQ(out.size(), 30u);
  for (int k : {0, 10, 20})
    EXPECT_LT(
        (out[static_cast<std::size_t>(k)].T_world_camera.translation() - gt_pose(k).translation()).norm(),
        1e-9);
  // Between keyframes only the drift accumulated since the keyframe remains (< 10 steps).
  EXPECT_LT((out[9].T_world_camera.translation() - gt_pose(9).translation()).norm(), 0.025);
}

// The ICP slips along x (a corridor's degenerate direction) by 'slip' per frame; the
// keyframes 0, 10, 20 come from SFM. Forward composition keeps the slip since the last
// keyframe, bracketing removes it (it is uniform in time here, so exactly).
TEST(Trajectory, BracketingSpreadsTheKeyframeDiscrepancy) {
  const World w;
  const auto run = [&](TrajectoryOptions::Between between) {
    TrajectoryOptions o = eq11_streaming();
    o.between = between;
    AbsoluteTrajectory traj(o);
    Eigen::Isometry3d slip = Eigen::Isometry3d::Identity();
    for (int i = 0; i <= 20; ++i) {
      slip.translation() = Eigen::Vector3d(-0.03 * i, 0, 0);
      traj.add_depth_pose(static_cast<std::uint64_t>(i), 0.1 * i, slip * gt_pose(i));
      if (i % 10 == 0) traj.add_keyframe(static_cast<std::uint64_t>(i), w.sfm_pose(gt_pose(i)), "sfm/0");
    }
    traj.set_registration(20, "sfm/0", w.s);
    return traj.take_ready();
  };
  const auto fwd = run(TrajectoryOptions::Between::kForward);
  const auto br = run(TrajectoryOptions::Between::kBracket);
  ASSERT_EQ(fwd.size(), 21u);
  ASSERT_EQ(br.size(), 21u);
  const auto err = [](const TrajectorySample& s) {
    return (s.T_world_camera.translation() - gt_pose(static_cast<int>(s.seq)).translation()).norm();
  };
  EXPECT_GT(err(fwd[9]), 0.2);  // 9 frames of slip: 0.27 m, rotated by the motion
  for (const auto& s : br) {
    EXPECT_LT(err(s), 1e-9) << s.seq;
    EXPECT_LT((s.T_world_camera.linear() - gt_pose(static_cast<int>(s.seq)).linear()).norm(), 1e-9) << s.seq;
  }
  EXPECT_EQ(br[5].source, "sfm:0-10");
  EXPECT_EQ(br[10].source, "sfm:10");  // a keyframe is its own SFM pose
  EXPECT_EQ(br[15].source, "sfm:10-20");
  EXPECT_EQ(fwd[5].source, "sfm:0");
}

// Frames leave with the registration current at the time; recompose_all() places them
// again with the latest one (a chain's later registrations use more tie points).
TEST(Trajectory, RecomposeAllUsesTheLatestRegistration) {
  const World w;
  AbsoluteTrajectory traj(eq11_streaming());
  for (int i = 0; i <= 10; ++i) {
    traj.add_depth_pose(static_cast<std::uint64_t>(i), 0.1 * i, gt_pose(i));
    if (i % 5 == 0) traj.add_keyframe(static_cast<std::uint64_t>(i), w.sfm_pose(gt_pose(i)), "sfm/0");
  }
  SfmToWorld off = w.s;
  off.T_world_sfm.translation() += Eigen::Vector3d(0.1, 0, 0);  // an early, poor registration
  traj.set_registration(5, "sfm/0", off);
  const auto early = traj.take_ready();
  ASSERT_EQ(early.size(), 6u);
  EXPECT_NEAR((early[0].T_world_camera.translation() - gt_pose(0).translation()).norm(), 0.1, 1e-9);
  traj.set_registration(10, "sfm/0", w.s);
  const auto all = traj.recompose_all();
  ASSERT_EQ(all.size(), 11u);
  for (const auto& s : all)
    EXPECT_LT((s.T_world_camera.matrix() - gt_pose(static_cast<int>(s.seq)).matrix()).norm(), 1e-9) << s.seq;
}

TEST(Trajectory, FramesWaitForRegistrationThenLeaveInOrder) {
  const World w;
  TrajectoryOptions o = eq11_streaming();
  o.max_lag_frames = 100;
  AbsoluteTrajectory traj(o);
  for (int i = 0; i < 10; ++i) traj.add_depth_pose(static_cast<std::uint64_t>(i), 0, gt_pose(i));
  EXPECT_TRUE(traj.take_ready().empty());  // no registered keyframe yet
  traj.add_keyframe(0, w.sfm_pose(gt_pose(0)), "sfm/0");
  traj.add_keyframe(5, w.sfm_pose(gt_pose(5)), "sfm/0");
  traj.set_registration(5, "sfm/0", w.s);
  auto out = traj.take_ready();
  ASSERT_EQ(out.size(), 6u);
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i].seq, i);
  out = traj.take_ready(true);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out.front().seq, 6u);
}

TEST(Trajectory, LagBoundReleasesUnregisteredFramesAsIcp) {
  TrajectoryOptions o = eq11_streaming();
  o.max_lag_frames = 3;
  AbsoluteTrajectory traj(o);
  for (int i = 0; i < 10; ++i) traj.add_depth_pose(static_cast<std::uint64_t>(i), 0, gt_pose(i));
  const auto out = traj.take_ready();
  ASSERT_EQ(out.size(), 7u);  // frames 0..6 are >= 3 frames behind frame 9
  EXPECT_EQ(out[0].source, "icp");
  EXPECT_LT((out[6].T_world_camera.matrix() - gt_pose(6).matrix()).norm(), 1e-12);
}

// The streaming output does not depend on the order the inputs arrive in: each frame is
// composed with the data up to the first answer (registration message) at or after it.
// Here all depth poses arrive first in one run and interleaved with the colour chain's
// answers in the other (a later, better registration must not change frames already
// covered by an earlier answer); both give the same poses bit for bit.
TEST(Trajectory, StreamingDoesNotDependOnArrivalOrder) {
  const World w;
  SfmToWorld early = w.s;
  early.T_world_sfm.translation() += Eigen::Vector3d(0.05, 0, 0);
  const auto depth = [](AbsoluteTrajectory& t, int from, int to) {
    for (int i = from; i < to; ++i) {
      t.add_depth_pose(static_cast<std::uint64_t>(i), 0.1 * i, gt_pose(i));
      t.add_depth_information(static_cast<std::uint64_t>(i), Information6d::Identity() * 1e4, 100);
      t.add_information_upto(static_cast<std::uint64_t>(i));
    }
  };
  const auto keyframes = [&](AbsoluteTrajectory& t, int from, int to) {
    for (int i = from; i < to; ++i)
      if (i % 5 == 0) t.add_keyframe(static_cast<std::uint64_t>(i), w.sfm_pose(gt_pose(i)), "sfm/0");
  };
  for (const auto streaming :
       {TrajectoryOptions::Streaming::kPoseGraph, TrajectoryOptions::Streaming::kEq11}) {
    TrajectoryOptions o;
    o.streaming = streaming;
    o.max_lag_frames = 1000;
    std::vector<TrajectorySample> a, b;
    const auto take = [](AbsoluteTrajectory& t, std::vector<TrajectorySample>& into, bool flush) {
      for (auto& s : t.take_ready(flush)) into.push_back(std::move(s));
    };
    {
      AbsoluteTrajectory t(o);
      t.set_wait_for_information(true);
      depth(t, 0, 40);
      keyframes(t, 0, 40);
      t.set_registration(10, "sfm/0", early);
      t.add_answer(15);
      t.set_registration(25, "sfm/0", w.s);
      take(t, a, false);
      take(t, a, true);
    }
    {
      AbsoluteTrajectory t(o);
      t.set_wait_for_information(true);
      depth(t, 0, 8);
      keyframes(t, 0, 12);
      t.set_registration(10, "sfm/0", early);
      take(t, b, false);  // waits: the depth pose of frame 10 has not arrived
      depth(t, 8, 16);
      take(t, b, false);
      t.add_answer(15);
      keyframes(t, 12, 40);
      take(t, b, false);
      depth(t, 16, 30);
      t.set_registration(25, "sfm/0", w.s);
      take(t, b, false);
      depth(t, 30, 40);
      take(t, b, true);
    }
    ASSERT_EQ(a.size(), 40u);
    ASSERT_EQ(b.size(), 40u);
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].seq, i);
      EXPECT_EQ(b[i].seq, i);
      EXPECT_EQ(a[i].source, b[i].source) << i;
      EXPECT_EQ(std::memcmp(a[i].T_world_camera.data(), b[i].T_world_camera.data(), sizeof(double) * 16), 0)
          << "frame " << i;
    }
    // Eq. 11: frames up to 10 carry the early registration's offset, frame 25 not (the
    // pose graph uses relative colour motion only, which the offset does not change).
    if (streaming == TrajectoryOptions::Streaming::kEq11) {
      EXPECT_GT((a[0].T_world_camera.translation() - gt_pose(0).translation()).norm(), 0.01);
    }
    EXPECT_LT((a[25].T_world_camera.translation() - gt_pose(25).translation()).norm(), 1e-6);
    EXPECT_LT((a[39].T_world_camera.translation() - gt_pose(39).translation()).norm(), 1e-6);
  }
}

// An answer without a registration (frame 5) before the first valid one (frame 10):
// the frames up to 5 are the depth poses whether or not registration 10 has already
// come when answer 5 is used.
TEST(Trajectory, ALaterRegistrationThatCameEarlyDoesNotChangeEarlierFrames) {
  const World w;
  TrajectoryOptions o;
  o.max_lag_frames = 1000;
  const auto run = [&](bool early) {
    AbsoluteTrajectory t(o);
    t.set_wait_for_information(true);
    for (int i = 0; i < 12; ++i) {
      t.add_depth_pose(static_cast<std::uint64_t>(i), 0.1 * i, gt_pose(i));
      t.add_depth_information(static_cast<std::uint64_t>(i), Information6d::Identity() * 1e4, 100);
      if (i % 5 == 0) t.add_keyframe(static_cast<std::uint64_t>(i), w.sfm_pose(gt_pose(i)), "sfm/0");
    }
    t.add_answer(5);
    if (early) t.set_registration(10, "sfm/0", w.s);
    t.add_information_upto(11);
    auto out = t.take_ready();
    if (!early) {
      t.set_registration(10, "sfm/0", w.s);
      for (auto& s : t.take_ready()) out.push_back(std::move(s));
    }
    return out;
  };
  const auto a = run(false), b = run(true);
  ASSERT_EQ(a.size(), 11u);
  ASSERT_EQ(b.size(), 11u);
  for (std::size_t i = 0; i <= 5; ++i) {
    EXPECT_EQ(a[i].source, "icp") << i;
    EXPECT_EQ(b[i].source, "icp") << i;
    EXPECT_EQ(std::memcmp(a[i].T_world_camera.data(), b[i].T_world_camera.data(), sizeof(double) * 16), 0)
        << i;
  }
}

// release: answered. A frame leaves once the colour chain has answered up to it: a frame
// with an answer of its own gets the pose graph over the data up to it, the others follow
// the depth motion from the last such frame. Fed step by step or all at once, the poses
// are the same bit for bit.
TEST(Trajectory, AnsweredReleaseLeavesEachFrameOnceTheColourChainPassedIt) {
  const World w;
  SfmToWorld off = w.s;  // a registration 5 cm off: the solved frames show it
  off.T_world_sfm.translation() += Eigen::Vector3d(0.05, 0, 0);
  TrajectoryOptions o;
  o.release = TrajectoryOptions::Release::kAnswered;
  o.max_lag_frames = 1000;
  const auto feed = [&](AbsoluteTrajectory& t, int from, int to) {
    for (int i = from; i < to; ++i) {
      const auto seq = static_cast<std::uint64_t>(i);
      Eigen::Isometry3d drift = gt_pose(i);
      drift.translation() += Eigen::Vector3d(0.002 * i, 0, 0);  // depth tracking drifts
      t.add_depth_pose(seq, 0.1 * i, drift);
      t.add_depth_information(seq, Information6d::Identity() * 1e4, 100);
      t.add_information_upto(seq);
      if (i % 5 == 0) t.add_keyframe(seq, w.sfm_pose(gt_pose(i)), "sfm/0");
    }
  };
  std::vector<TrajectorySample> a, b;
  const auto take = [](AbsoluteTrajectory& t, std::vector<TrajectorySample>& into, bool flush = false) {
    for (auto& s : t.take_ready(flush)) into.push_back(std::move(s));
  };
  {
    AbsoluteTrajectory t(o);
    t.set_wait_for_information(true);
    feed(t, 0, 8);
    take(t, a);
    EXPECT_TRUE(a.empty());  // nothing answered yet
    t.set_answered_upto(3);
    take(t, a);
    ASSERT_EQ(a.size(), 4u);  // frames 0-3: no answer before them, the depth poses
    EXPECT_EQ(a[3].source, "icp");
    t.set_registration(5, "sfm/0", off);
    take(t, a);
    EXPECT_EQ(a.size(), 4u);  // the answer at 5 waits until the chain has passed it
    t.set_answered_upto(7);
    take(t, a);
    ASSERT_EQ(a.size(), 8u);
    EXPECT_EQ(a[4].source, "icp");
    EXPECT_EQ(a[5].source.rfind("graph:", 0), 0u) << a[5].source;
    EXPECT_EQ(a[7].source, "graph:5+icp");
    feed(t, 8, 20);
    t.set_registration(10, "sfm/0", w.s);
    t.set_answered_upto(19);
    take(t, a);
    take(t, a, true);
  }
  {
    AbsoluteTrajectory t(o);
    t.set_wait_for_information(true);
    feed(t, 0, 20);
    t.set_registration(5, "sfm/0", off);
    t.set_registration(10, "sfm/0", w.s);
    t.set_answered_upto(19);
    take(t, b);
    take(t, b, true);
  }
  ASSERT_EQ(a.size(), 20u);
  ASSERT_EQ(b.size(), 20u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].seq, i);
    EXPECT_EQ(a[i].source, b[i].source) << i;
    EXPECT_EQ(std::memcmp(a[i].T_world_camera.data(), b[i].T_world_camera.data(), sizeof(double) * 16), 0)
        << "frame " << i;
  }
  // Frame 7 follows the depth motion from frame 5's solved pose.
  const auto D = [](int i) {
    Eigen::Isometry3d d = gt_pose(i);
    d.translation() += Eigen::Vector3d(0.002 * i, 0, 0);
    return d;
  };
  const Eigen::Isometry3d expect7 = a[5].T_world_camera * D(5).inverse() * D(7);
  EXPECT_LT((a[7].T_world_camera.matrix() - expect7.matrix()).norm(), 1e-12);
  EXPECT_EQ(a[12].source, "graph:10+icp");
}

// release: adaptive. As answered while depth tracking since the last solved frame sees
// every translation direction; from the first frame whose alignment leaves one unobserved
// (a corridor's axis), the frames wait for the answer covering them and take its solve.
TEST(Trajectory, AdaptiveReleaseWaitsWhereDepthTrackingIsDegenerate) {
  const World w;
  const auto run = [&](TrajectoryOptions::Release release) {
    TrajectoryOptions o;
    o.release = release;
    o.max_lag_frames = 1000;
    AbsoluteTrajectory t(o);
    t.set_wait_for_information(true);
    // Frames 7 and 8 align with the x translation unobserved (share 1e-4 < 0.03).
    Information6d weak = Information6d::Identity() * 1e4;
    weak(3, 3) = 1.0;
    for (int i = 0; i < 11; ++i) {
      const auto seq = static_cast<std::uint64_t>(i);
      Eigen::Isometry3d drift = gt_pose(i);
      drift.translation() += Eigen::Vector3d(0.002 * i, 0, 0);
      t.add_depth_pose(seq, 0.1 * i, drift);
      t.add_depth_information(seq, i == 7 || i == 8 ? weak : Information6d::Identity() * 1e4, 100);
      t.add_information_upto(seq);
      if (i % 5 == 0) t.add_keyframe(seq, w.sfm_pose(gt_pose(i)), "sfm/0");
    }
    t.set_registration(5, "sfm/0", w.s);
    t.set_answered_upto(9);
    std::vector<TrajectorySample> out = t.take_ready(false);
    const std::size_t before_answer = out.size();
    t.set_registration(10, "sfm/0", w.s);
    t.set_answered_upto(10);
    for (auto& x : t.take_ready(false)) out.push_back(std::move(x));
    return std::make_pair(before_answer, out);
  };
  const auto [adaptive_early, adaptive] = run(TrajectoryOptions::Release::kAdaptive);
  const auto [answered_early, answered] = run(TrajectoryOptions::Release::kAnswered);
  EXPECT_EQ(answered_early, 10u);  // answered: 0-9 leave before the answer at 10
  EXPECT_EQ(adaptive_early, 7u);   // adaptive: 0-6; 7 is degenerate since the solve at 5
  ASSERT_EQ(adaptive.size(), 11u);
  ASSERT_EQ(answered.size(), 11u);
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(adaptive[i].source, answered[i].source) << i;
    EXPECT_EQ(std::memcmp(adaptive[i].T_world_camera.data(), answered[i].T_world_camera.data(),
                          sizeof(double) * 16),
              0)
        << "frame " << i;
  }
  EXPECT_EQ(answered[8].source, "graph:5+icp");
  // Frames 7-9 of adaptive come from the solve up to the answer at 10, as with covered.
  for (std::size_t i = 7; i < 10; ++i) EXPECT_EQ(adaptive[i].source.rfind("graph:", 0), 0u) << i;
  EXPECT_NE(adaptive[8].source, "graph:5+icp");
  EXPECT_GT((adaptive[8].T_world_camera.translation() - answered[8].T_world_camera.translation()).norm(),
            1e-6);
}

// With streaming_loops and wait_for_loops, a colour answer is used only once the loop
// closures have answered up to it: the streaming solve over the data up to it then has
// every loop edge up to it. Without streaming_loops they are left to the final graph.
TEST(Trajectory, StreamingWaitsForTheLoopAnswers) {
  const World w;
  TrajectoryOptions o;
  o.max_lag_frames = 1000;
  o.streaming_loops = true;
  AbsoluteTrajectory t(o);
  t.set_wait_for_loops(true);
  for (int i = 0; i < 20; ++i) {
    t.add_depth_pose(static_cast<std::uint64_t>(i), 0.1 * i, gt_pose(i));
    if (i % 5 == 0) t.add_keyframe(static_cast<std::uint64_t>(i), w.sfm_pose(gt_pose(i)), "sfm/0");
  }
  t.set_registration(15, "sfm/0", w.s);
  t.add_loops_upto(14);
  EXPECT_TRUE(t.take_ready().empty());
  ASSERT_TRUE(t.add_loop(2, 15, gt_pose(2).inverse() * gt_pose(15), Information6d::Identity() * 100, 100));
  t.add_loops_upto(15);
  const auto out = t.take_ready();
  ASSERT_EQ(out.size(), 16u);
  EXPECT_EQ(out[2].source, "graph:2");  // the loop's end is a vertex
  for (const auto& s : out)
    EXPECT_LT((s.T_world_camera.matrix() - gt_pose(static_cast<int>(s.seq)).matrix()).norm(), 1e-6) << s.seq;
}

TEST(Trajectory, LoopsLeftToTheFinalGraphByDefault) {
  const World w;
  TrajectoryOptions o;
  o.max_lag_frames = 1000;
  AbsoluteTrajectory t(o);
  t.set_wait_for_loops(true);  // no effect without streaming_loops
  for (int i = 0; i < 20; ++i) {
    t.add_depth_pose(static_cast<std::uint64_t>(i), 0.1 * i, gt_pose(i));
    if (i % 5 == 0) t.add_keyframe(static_cast<std::uint64_t>(i), w.sfm_pose(gt_pose(i)), "sfm/0");
  }
  ASSERT_TRUE(t.add_loop(2, 15, gt_pose(2).inverse() * gt_pose(15), Information6d::Identity() * 100, 100));
  t.set_registration(15, "sfm/0", w.s);
  const auto out = t.take_ready();
  ASSERT_EQ(out.size(), 16u);
  EXPECT_EQ(out[2].source, "graph:0-5");  // not a vertex: no loop edge in the streaming solve
  FinalReport rep;
  const auto final_poses = t.recompose_final(&rep);
  EXPECT_EQ(rep.loop_edges, 1);
  EXPECT_EQ(final_poses[2].source, "graph:2");
}

TEST(Trajectory, CameraOffsetAppliedAfterTheSimilarity) {
  World w;
  Eigen::Isometry3d T_color_depth = Eigen::Isometry3d::Identity();
  T_color_depth.translation() = Eigen::Vector3d(0.025, 0, 0);  // metric: must not be scaled
  AbsoluteTrajectory traj(eq11_streaming());
  traj.set_camera_offset(T_color_depth);
  for (int i = 0; i < 5; ++i) {
    const Eigen::Isometry3d depth_cam = gt_pose(i);
    traj.add_depth_pose(static_cast<std::uint64_t>(i), 0, depth_cam);
    traj.add_keyframe(static_cast<std::uint64_t>(i), w.sfm_pose(depth_cam * T_color_depth.inverse()),
                      "sfm/0");
  }
  traj.set_registration(4, "sfm/0", w.s);
  for (const auto& s : traj.take_ready())
    EXPECT_LT((s.T_world_camera.matrix() - gt_pose(static_cast<int>(s.seq)).matrix()).norm(), 1e-9);
}

TEST(VoxelCloud, AveragesWithinAVoxel) {
  VoxelCloud c(0.1);
  const std::array<std::uint8_t, 3> red{255, 0, 0};
  c.add({0.01, 0.01, 0.01}, &red);
  c.add({0.03, 0.05, 0.07}, &red);
  c.add({0.51, 0.0, 0.0}, &red);
  std::vector<Eigen::Vector3f> xyz;
  std::vector<std::array<std::uint8_t, 3>> rgb;
  c.points(xyz, rgb);
  ASSERT_EQ(xyz.size(), 2u);
  EXPECT_EQ(rgb[0][0], 255);
}

}  // namespace
}  // namespace rgbdflow::mapping
