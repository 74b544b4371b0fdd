// The keyframe pose graph on synthetic chains with known truth: exact edges leave the
// poses, a degenerate depth direction is filled in by colour edges, the robust loss
// keeps a gross outlier from pulling the solution (and, warm-started, keeps the edges
// that repair a tracking slip), the solve is bit for bit repeatable,
// the final trajectory of AbsoluteTrajectory never departs from the depth one
// without other edges, a loop closure pulls a drifted chain back (a wrong one does not),
// feature edges place frames where depth tracking slid, and the colour edges' sigmas
// estimated from the residuals come out as the noise they were made with, and the
// diagnostic that takes the colour rotations from the ground truth does so.
#include "rgbdflow/trajectory/pose_graph.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "rgbdflow/trajectory/absolute_trajectory.hpp"
#include "rgbdflow/trajectory/trajectory_builder.hpp"

namespace rgbdflow::mapping {
namespace {

Eigen::Isometry3d truth(int i) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      Eigen::AngleAxisd(0.02 * i, Eigen::Vector3d::UnitX()).toRotationMatrix();  // keeps the corridor axis x
  t.translation() = Eigen::Vector3d(0.05 * i, 0.01 * std::sin(0.3 * i), 0.1 * i);
  return t;
}

// ICP along a corridor: well constrained except translation along x (the corridor axis).
Information6d corridor_information() {
  Information6d info = Information6d::Zero();
  info.diagonal() << 1e6, 1e6, 1e6, 1, 1e6, 1e6;  // x: 1 m, else 1 mm / 1 mrad
  return info;
}

TEST(PoseGraph, ExactEdgesLeaveThePoses) {
  PoseGraph g;
  for (int i = 0; i <= 5; ++i) g.add_vertex(static_cast<std::uint64_t>(i), truth(i), i == 0);
  for (int i = 1; i <= 5; ++i)
    g.add_edge({static_cast<std::uint64_t>(i - 1), static_cast<std::uint64_t>(i),
                truth(i - 1).inverse() * truth(i), corridor_information(), "depth", false});
  const PoseGraphResult r = g.solve({});
  ASSERT_TRUE(r.solved) << r.status;
  EXPECT_NEAR(r.final_cost, 0, 1e-18);
  for (int i = 0; i <= 5; ++i)
    EXPECT_LT((g.pose(static_cast<std::uint64_t>(i)).matrix() - truth(i).matrix()).norm(), 1e-12) << i;
  EXPECT_EQ(r.edges_by_kind.at("depth").first, 5);
}

// Depth edges slip 3 cm per step along x (their weak direction); colour edges between
// consecutive vertices and every second one are exact but weak in every direction: the
// solve takes x from colour and the rest from depth. One colour edge is 0.5 m off along
// x: the Cauchy loss keeps it from pulling the solution, plain least squares does not.
struct Slip {
  PoseGraph g;
  Slip(bool outlier) {
    for (int i = 0; i <= 10; ++i) {
      Eigen::Isometry3d slipped = truth(i);
      slipped.translation().x() -= 0.03 * i;
      g.add_vertex(static_cast<std::uint64_t>(i), slipped, i == 0);
    }
    for (int i = 1; i <= 10; ++i) {
      Eigen::Isometry3d d = truth(i - 1).inverse() * truth(i);
      d.translation() -= truth(i - 1).linear().transpose() * Eigen::Vector3d(0.03, 0, 0);
      g.add_edge({static_cast<std::uint64_t>(i - 1), static_cast<std::uint64_t>(i), d, corridor_information(),
                  "depth", false});
    }
    Information6d colour = Information6d::Zero();
    colour.diagonal() << Eigen::Vector3d::Constant(1e4), Eigen::Vector3d::Constant(1e4);  // 1 cm, 0.6 deg
    for (int step : {1, 2})
      for (int i = step; i <= 10; i += step) {
        Eigen::Isometry3d c = truth(i - step).inverse() * truth(i);
        if (outlier && step == 2 && i == 6) c.translation() += Eigen::Vector3d(0.5, 0, 0);
        g.add_edge(
            {static_cast<std::uint64_t>(i - step), static_cast<std::uint64_t>(i), c, colour, "colour", true});
      }
  }
  double max_error() const {
    double e = 0;
    for (int i = 0; i <= 10; ++i)
      e = std::max(e, (g.pose(static_cast<std::uint64_t>(i)).translation() - truth(i).translation()).norm());
    return e;
  }
};

TEST(PoseGraph, ColourEdgesFillTheDegenerateDepthDirection) {
  Slip s(false);
  EXPECT_GT(s.max_error(), 0.29);  // before: 10 steps of 3 cm
  const PoseGraphResult r = s.g.solve({});
  ASSERT_TRUE(r.solved) << r.status;
  EXPECT_LT(s.max_error(), 1e-3);
  EXPECT_EQ(r.edges_by_kind.at("colour").second, 0);
}

TEST(PoseGraph, RobustLossKeepsAnOutlierFromPullingTheSolution) {
  Slip robust(true), plain(true);
  PoseGraphOptions o;
  ASSERT_TRUE(robust.g.solve(o).solved);
  o.loss = RobustLoss::kNone;
  ASSERT_TRUE(plain.g.solve(o).solved);
  EXPECT_GT(plain.max_error(), 0.1);
  EXPECT_LT(robust.max_error(), 0.01);
  Slip huber(true);
  o.loss = RobustLoss::kHuber;
  const PoseGraphResult r = huber.g.solve(o);
  EXPECT_LT(huber.max_error(), plain.max_error());
  EXPECT_GE(r.edges_by_kind.at("colour").second, 1);
}

// Depth tracking slips 0.1 m per step over four steps, along the direction it measures
// worst (aliasing along a corridor), and the graph starts from the tracked poses. The
// exact colour edge across the slip is 40 sigma off there (the depth chain: 6.7 sigma):
// with the robust loss from the start Cauchy drops it and the slip stays; least squares
// first and Cauchy from that solution keep it.
TEST(PoseGraph, WarmStartKeepsTheEdgesThatRepairATrackingSlip) {
  const auto slip = [](int i) { return 0.1 * std::clamp(i - 4, 0, 4); };  // vertices 5..8
  const auto solve = [&slip](bool warm_start) {
    PoseGraph g;
    for (int i = 0; i <= 12; ++i) {
      Eigen::Isometry3d tracked = truth(i);
      tracked.translation().x() -= slip(i);
      g.add_vertex(static_cast<std::uint64_t>(i), tracked, i == 0);
    }
    Information6d depth = corridor_information();
    depth(3, 3) = 1 / (0.03 * 0.03);  // x: 3 cm
    for (int i = 1; i <= 12; ++i) {
      Eigen::Isometry3d d = truth(i - 1).inverse() * truth(i);
      d.translation() -= truth(i - 1).linear().transpose() * Eigen::Vector3d(slip(i) - slip(i - 1), 0, 0);
      g.add_edge(
          {static_cast<std::uint64_t>(i - 1), static_cast<std::uint64_t>(i), d, depth, "depth", false});
    }
    Information6d colour = Information6d::Zero();
    colour.diagonal() << Eigen::Vector3d::Constant(1e4), Eigen::Vector3d::Constant(1e4);  // 1 cm, 0.6 deg
    for (int i : {4, 8, 12})
      g.add_edge({static_cast<std::uint64_t>(i - 4), static_cast<std::uint64_t>(i),
                  truth(i - 4).inverse() * truth(i), colour, "colour", true});
    PoseGraphOptions o;
    o.warm_start = warm_start;
    const PoseGraphResult r = g.solve(o);
    EXPECT_TRUE(r.solved) << r.status;
    double e = 0;
    for (int i = 0; i <= 12; ++i)
      e = std::max(e, (g.pose(static_cast<std::uint64_t>(i)).translation() - truth(i).translation()).norm());
    return std::make_pair(e, r.edges_by_kind.at("colour").second);
  };
  const auto [cold, cold_dropped] = solve(false);
  const auto [warm, warm_dropped] = solve(true);
  EXPECT_GT(cold, 0.25);  // most of the 0.4 m slip stays
  EXPECT_GE(cold_dropped, 1);
  EXPECT_LT(warm, 0.015);  // least squares: 0.4 m * 1 cm^2 / (1 cm^2 + 4 * (3 cm)^2) = 10.8 mm
  EXPECT_EQ(warm_dropped, 0);
}

TEST(PoseGraph, SolvesBitForBitTheSame) {
  Slip a(true), b(true);
  a.g.solve({});
  b.g.solve({});
  for (int i = 0; i <= 10; ++i) {
    const Eigen::Matrix4d A = a.g.pose(static_cast<std::uint64_t>(i)).matrix(),
                          B = b.g.pose(static_cast<std::uint64_t>(i)).matrix();
    EXPECT_EQ(std::memcmp(A.data(), B.data(), sizeof(double) * 16), 0) << i;
  }
}

// Depth edges between consecutive vertices with the noise their information states
// (1 mrad, 1 mm); colour edges two vertices apart whose stated sigmas are wrong: 0.2 mrad
// for 1 mrad of rotation noise, 10 mm for 2 mm of translation noise. Variance component
// estimation on the colour kind finds both factors (5 and 0.2) and the poses improve.
// (Each colour edge is checked by the two depth edges beside it, 1.4 mrad and 1.4 mm:
// a colour group far more precise than that would leave its factor undetermined.)
struct MisweightedColour {
  PoseGraph g;
  explicit MisweightedColour(std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n01(0, 1);
    const auto noisy = [&](const Eigen::Isometry3d& T, double s_rot, double s_t) {
      const Eigen::Vector3d w(n01(rng), n01(rng), n01(rng)), t(n01(rng), n01(rng), n01(rng));
      Eigen::Isometry3d out = T;
      out.linear() = T.linear() * Eigen::AngleAxisd(s_rot * w.norm(), w.normalized()).toRotationMatrix();
      out.translation() += s_t * t;
      return out;
    };
    Information6d depth = Information6d::Zero(), colour = Information6d::Zero();
    depth.diagonal() << 1e6, 1e6, 1e6, 1e6, 1e6, 1e6;
    colour.diagonal() << 2.5e7, 2.5e7, 2.5e7, 1e4, 1e4, 1e4;  // stated: 0.2 mrad, 10 mm
    for (int i = 0; i <= 40; ++i) g.add_vertex(static_cast<std::uint64_t>(i), truth(i), i == 0);
    for (int i = 1; i <= 40; ++i)
      g.add_edge({static_cast<std::uint64_t>(i - 1), static_cast<std::uint64_t>(i),
                  noisy(truth(i - 1).inverse() * truth(i), 1e-3, 1e-3), depth, "depth", false});
    for (int i = 2; i <= 40; ++i)
      g.add_edge({static_cast<std::uint64_t>(i - 2), static_cast<std::uint64_t>(i),
                  noisy(truth(i - 2).inverse() * truth(i), 1e-3, 2e-3), colour, "colour", true});
  }
  double rotation_error() const {
    double sum = 0;
    for (int i = 0; i <= 40; ++i)
      sum += Eigen::AngleAxisd(truth(i).linear().transpose() * g.pose(static_cast<std::uint64_t>(i)).linear())
                 .angle();
    return sum / 41;
  }
};

TEST(PoseGraph, EstimatedColourSigmasMatchTheirNoise) {
  PoseGraphOptions o;
  o.loss = RobustLoss::kNone;
  MisweightedColour fixed(3), estimated(3);
  const PoseGraphResult r0 = fixed.g.solve(o);
  ASSERT_TRUE(r0.solved) << r0.status;
  EXPECT_TRUE(r0.sigma_factors.empty());  // weight_rounds 0: the informations as given
  o.weight_rounds = 5;
  o.weight_kinds = {"colour"};
  const PoseGraphResult r = estimated.g.solve(o);
  ASSERT_TRUE(r.solved) << r.status;
  ASSERT_EQ(r.sigma_factors.count("colour rotation"), 1u);
  ASSERT_EQ(r.sigma_factors.count("colour translation"), 1u);
  EXPECT_EQ(r.sigma_factors.count("depth"), 0u);  // the reference: not estimated
  EXPECT_NEAR(r.sigma_factors.at("colour rotation").first, 5.0, 1.0);
  EXPECT_NEAR(r.sigma_factors.at("colour translation").first, 0.2, 0.05);
  EXPECT_GT(r.sigma_factors.at("colour rotation").second, 2.0);  // redundancy
  // The weights are right on average, not in every draw: the mean error over draws.
  double sum_fixed = 0, sum_estimated = 0;
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    MisweightedColour a(seed), b(seed);
    PoseGraphOptions as_given = o;
    as_given.weight_rounds = 0;
    a.g.solve(as_given);
    b.g.solve(o);
    sum_fixed += a.rotation_error();
    sum_estimated += b.rotation_error();
  }
  EXPECT_LT(sum_estimated, 0.97 * sum_fixed);
}

TEST(PoseGraph, RejectsEdgesToUnknownVertices) {
  PoseGraph g;
  g.add_vertex(0, Eigen::Isometry3d::Identity());
  EXPECT_THROW(g.add_edge({0, 1, Eigen::Isometry3d::Identity(), Information6d::Identity(), "depth"}),
               std::invalid_argument);
  Information6d bad = Information6d::Identity();
  bad(0, 0) = std::nan("");
  g.add_vertex(1, Eigen::Isometry3d::Identity());
  EXPECT_THROW(g.add_edge({0, 1, Eigen::Isometry3d::Identity(), bad, "depth"}), std::invalid_argument);
  const PoseGraphResult none = PoseGraph().solve({});
  EXPECT_TRUE(none.solved);
  EXPECT_EQ(none.iterations, 0);
}

// Two pure translations: the covariances add; with a rotation first, the second one's
// covariance is turned into the first frame.
TEST(MotionCovariance, ComposesCovariancesWithTheAdjoint) {
  Information6d a = Information6d::Zero(), b = Information6d::Zero();
  a.diagonal() << 1e4, 1e4, 1e4, 100, 400, 900;  // sigma 0.1 / 0.05 / 0.033 m
  b.diagonal() << 1e4, 1e4, 1e4, 900, 100, 100;  // sigma 0.033 / 0.1 / 0.1 m
  MotionCovariance c;
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  c.append(step, a);
  c.append(step, b);
  const Eigen::Matrix<double, 6, 6> cov = c.information().inverse();
  EXPECT_NEAR(cov(3, 3), 1.0 / 100 + 1.0 / 900, 1e-9);
  EXPECT_NEAR(cov(4, 4), 1.0 / 400 + 1.0 / 100, 1e-9);
  MotionCovariance turned;
  Eigen::Isometry3d quarter = Eigen::Isometry3d::Identity();
  quarter.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  turned.append(quarter, a);
  turned.append(step, b);  // b's x is the first frame's y
  const Eigen::Matrix<double, 6, 6> cov2 = turned.information().inverse();
  EXPECT_NEAR(cov2(4, 4), 1.0 / 400 + 1.0 / 900, 1e-9);
  EXPECT_NEAR(cov2(3, 3), 1.0 / 100 + 1.0 / 100, 1e-9);
  EXPECT_EQ(turned.steps(), 2);
}

// Frame-to-keyframe tracking: every frame is one alignment against its keyframe, so the
// motion between two frames of one keyframe has the covariance of those two alignments,
// not of every frame in between; the gate's chained bound composes every frame.
TEST(TrackedMotion, CovarianceFollowsTheFramesTheAlignmentsWereMadeAgainst) {
  AbsoluteTrajectory t;
  Information6d per_inlier = Information6d::Identity() * 1e-4;
  for (int i = 0; i <= 20; ++i) {
    const auto seq = static_cast<std::uint64_t>(i);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.01 * i, 0, 0);
    t.add_depth_pose(seq, 0.1 * i, T);
    // Frames 1-10 aligned to keyframe 0, 11-20 to keyframe 10 (frame 10 itself to 0).
    const std::uint64_t keyframe = i <= 10 ? 0 : 10;
    if (i > 0) t.add_depth_information(seq, per_inlier * 100, 100, keyframe);
  }
  const double s2 = 0.003 * 0.003;  // TrajectoryOptions::depth_sigma_m
  const double one = s2 / 1e-4;     // one alignment, per component: s2 / (information per inlier)
  const auto a = t.tracked(0, 7);   // one alignment: 7 against keyframe 0
  EXPECT_NEAR(a.covariance(3, 3), one, 1e-12);
  EXPECT_EQ(a.measured, 1);
  const auto b = t.tracked(3, 7);  // two alignments against the same keyframe
  EXPECT_NEAR(b.covariance(3, 3), 2 * one, 1e-12);
  EXPECT_EQ(b.measured, 2);
  const auto c = t.tracked(5, 15);  // 5 -> 0 and 0 -> 10 -> 15
  EXPECT_NEAR(c.covariance(3, 3), 3 * one, 1e-12);
  EXPECT_NEAR((c.T_a_b.translation() - Eigen::Vector3d(0.1, 0, 0)).norm(), 0, 1e-12);
  const auto chained = t.tracked_chained(5, 15);  // every frame between: ten alignments
  EXPECT_NEAR(chained.covariance(3, 3), 10 * one, 1e-12);
  // Without the keyframe the same information is a chain of frame-to-frame alignments.
  AbsoluteTrajectory f2f;
  for (int i = 0; i <= 20; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.01 * i, 0, 0);
    f2f.add_depth_pose(static_cast<std::uint64_t>(i), 0.1 * i, T);
    if (i > 0) f2f.add_depth_information(static_cast<std::uint64_t>(i), per_inlier * 100, 100);
  }
  EXPECT_NEAR(f2f.tracked(5, 15).covariance(3, 3), 10 * one, 1e-12);
}

// With no colour edge the final trajectory is the depth one, exactly; with SFM keyframes
// the pose graph removes a slip along the depth's weak direction.
TEST(FinalTrajectory, PoseGraphNeverDepartsFromDepthWithoutColourAndFixesTheSlip) {
  const auto feed = [](AbsoluteTrajectory& t, bool keyframes) {
    Eigen::Isometry3d slip = Eigen::Isometry3d::Identity();
    for (int i = 0; i <= 30; ++i) {
      slip.translation() = Eigen::Vector3d(-0.01 * i, 0, 0);
      const auto seq = static_cast<std::uint64_t>(i);
      t.add_depth_pose(seq, 0.1 * i, slip * truth(i));
      // Per inlier: n n^T of walls, floor and ceiling parallel to x (and |p x n|^2 ~ 1 m^2).
      Information6d per_inlier = Information6d::Identity();
      per_inlier(3, 3) = 1e-4;
      if (i > 0) t.add_depth_information(seq, per_inlier * 1000, 1000);
      if (keyframes && i % 6 == 0) t.add_keyframe(seq, truth(0).inverse() * truth(i), "sfm/0");
    }
    if (keyframes) {
      SfmToWorld s;
      s.T_world_sfm = truth(0);
      t.set_registration(30, "sfm/0", s);
    }
  };
  AbsoluteTrajectory depth_only;
  feed(depth_only, false);
  FinalReport rep;
  const auto out = depth_only.recompose_final(&rep);
  ASSERT_TRUE(rep.graph);
  ASSERT_EQ(out.size(), 31u);
  for (const auto& s : out)
    EXPECT_LT((s.T_world_camera.matrix() - depth_only.depth_pose(s.seq)->matrix()).norm(), 1e-9) << s.seq;
  EXPECT_EQ(rep.depth_frames_with_information, 30);

  AbsoluteTrajectory with_colour;
  feed(with_colour, true);
  const auto fixed = with_colour.recompose_final(&rep);
  ASSERT_EQ(fixed.size(), 31u);
  double worst = 0;
  for (const auto& s : fixed)
    worst = std::max(worst,
                     (s.T_world_camera.translation() - truth(static_cast<int>(s.seq)).translation()).norm());
  EXPECT_LT(worst, 0.005) << rep.summary();  // the depth slip alone reaches 0.30 m
  EXPECT_EQ(rep.result.edges_by_kind.at("colour").first, 5);

  TrajectoryOptions eq11;
  eq11.final_mode = TrajectoryOptions::Final::kEq11;
  AbsoluteTrajectory paper(eq11);
  feed(paper, true);
  const auto p = paper.recompose_final(&rep);
  EXPECT_FALSE(rep.graph);
  ASSERT_EQ(p.size(), 31u);
  EXPECT_EQ(p[12].source, "sfm:12");
}

// Depth tracking constrained in every direction and exact; the colour chain's scale is
// 20 % off (a wrong Pauta scale): every colour edge, and the chain as a whole, disagrees
// with the tracked motion beyond both uncertainties. The gate refuses them, says why, and
// the final trajectory is the depth one; without the gate the colour edges pull it off
// when they carry translation on every axis (less when their sigmas are estimated from
// the residuals); with translation only on depth's degenerate axes they cannot.
TEST(FinalTrajectory, ConsistencyGateRefusesAColourChainWithAWrongScale) {
  const auto feed = [](AbsoluteTrajectory& t) {
    for (int i = 0; i <= 30; ++i) {
      const auto seq = static_cast<std::uint64_t>(i);
      t.add_depth_pose(seq, 0.1 * i, truth(i));
      if (i > 0) t.add_depth_information(seq, Information6d::Identity() * 1000, 1000);
      if (i % 6 == 0) t.add_keyframe(seq, truth(0).inverse() * truth(i), "sfm/0");
    }
    SfmToWorld s;
    s.T_world_sfm = truth(0);
    s.scale_xyz.setConstant(1.2);
    t.set_registration(30, "sfm/0", s);
  };
  AbsoluteTrajectory gated;
  feed(gated);
  FinalReport rep;
  const auto out = gated.recompose_final(&rep);
  ASSERT_EQ(out.size(), 31u);
  EXPECT_EQ(rep.colour_edges_used, 0);
  EXPECT_EQ(rep.colour_edges_refused, 5) << rep.summary();
  ASSERT_FALSE(rep.refusals.empty());
  EXPECT_NE(rep.refusals[0].find("from depth tracking"), std::string::npos) << rep.refusals[0];
  for (const auto& s : out)
    EXPECT_LT((s.T_world_camera.matrix() - truth(static_cast<int>(s.seq)).matrix()).norm(), 1e-9) << s.seq;

  TrajectoryOptions off;
  off.colour_gate_p = 0;
  off.colour_weight_rounds = 0;
  off.colour_full_translation = true;  // default: no colour translation where depth sees every axis
  AbsoluteTrajectory ungated(off);
  feed(ungated);
  const auto pulled = ungated.recompose_final(&rep);
  EXPECT_EQ(rep.colour_edges_used, 5);
  const double pull = (pulled.back().T_world_camera.translation() - truth(30).translation()).norm();
  EXPECT_GT(pull, 0.01);
  // With the default translation (only on the axes depth leaves degenerate: none here)
  // the wrongly scaled edges hold rotations alone, which the scale does not touch.
  TrajectoryOptions rotation_only;
  rotation_only.colour_gate_p = 0;
  AbsoluteTrajectory unpulled(rotation_only);
  feed(unpulled);
  for (const auto& s : unpulled.recompose_final(&rep))
    EXPECT_LT((s.T_world_camera.matrix() - truth(static_cast<int>(s.seq)).matrix()).norm(), 1e-6) << s.seq;
  EXPECT_EQ(rep.colour_edges_used, 5);
  // With the colour sigmas estimated from the residuals the wrong edges weigh less.
  off.colour_weight_rounds = 1;
  AbsoluteTrajectory estimated(off);
  feed(estimated);
  const auto less = estimated.recompose_final(&rep);
  ASSERT_EQ(rep.result.sigma_factors.count("colour translation"), 1u) << rep.summary();
  EXPECT_GT(rep.result.sigma_factors.at("colour translation").first, 1.0);
  EXPECT_LT((less.back().T_world_camera.translation() - truth(30).translation()).norm(), pull);
}

// A corridor tracked with x (its axis) weak: 0.5 % of each alignment's translation
// information, below degenerate_share. Between frames 8 and 9 the tracker slides 0.5 m
// along x (a keyframe aligned one door spacing off), seven sigmas of the chained bound.
// The colour edge 6 -> 12 across it is right; the gate, open along x, takes it and the
// final trajectory is repaired from the keyframe after the slide on (the frames between
// share the correction by their covariance). With degenerate_share 0 the gate is closed
// on every direction and refuses it, and the slide stays.
TEST(FinalTrajectory, ColourGateLeavesTheDegenerateDirectionOpen) {
  const auto run = [](double share, FinalReport& rep) {
    TrajectoryOptions o;
    o.degenerate_share = share;
    AbsoluteTrajectory t(o);
    Information6d per_inlier = Information6d::Identity();
    per_inlier(3, 3) = 1e-2;
    for (int i = 0; i <= 30; ++i) {
      const auto seq = static_cast<std::uint64_t>(i);
      Eigen::Isometry3d slip = Eigen::Isometry3d::Identity();
      slip.translation() = Eigen::Vector3d(i >= 9 ? -0.5 : 0, 0, 0);
      t.add_depth_pose(seq, 0.1 * i, slip * truth(i));
      if (i > 0) t.add_depth_information(seq, per_inlier * 1000, 1000);
      if (i % 6 == 0) t.add_keyframe(seq, truth(0).inverse() * truth(i), "sfm/0");
    }
    SfmToWorld s;
    s.T_world_sfm = truth(0);
    t.set_registration(30, "sfm/0", s);
    return t.recompose_final(&rep);
  };
  FinalReport rep;
  const auto open = run(0.03, rep);
  EXPECT_EQ(rep.colour_edges_refused, 0) << rep.summary();
  EXPECT_EQ(rep.depth_weak_alignments, 30);
  const auto error = [](const TrajectorySample& s) {
    return (s.T_world_camera.translation() - truth(static_cast<int>(s.seq)).translation()).norm();
  };
  ASSERT_EQ(open.size(), 31u);
  for (std::size_t i = 12; i < open.size(); ++i)
    EXPECT_LT(error(open[i]), 0.02) << i << ": " << rep.summary();
  const auto closed = run(0, rep);
  EXPECT_GT(error(closed.back()), 0.4);  // the slide stays
  EXPECT_GE(rep.colour_edges_refused, 1) << rep.summary();
  ASSERT_FALSE(rep.refusals.empty());
  EXPECT_NE(rep.refusals[0].find("6->12"), std::string::npos) << rep.refusals[0];
}

// Around a circle of 1 m radius and back (frame 60 revisits frame 0 from 5 cm away);
// depth tracking turns 0.05 deg too far about the vertical each frame (3 deg at the end),
// its information constraining translation 10x better than rotation (as the drift
// says). A loop edge 0 -> 60 with the true motion pulls the chain back; a wrong one
// (0.5 m off) is refused by the consistency gate, and without it down-weighted by the
// robust loss: it leaves the chain.
Eigen::Isometry3d circle(int i) {
  const double a = 2 * M_PI * i / 60.0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(std::sin(a), 0, 1 - std::cos(a)) + Eigen::Vector3d(0, 0, 0.05) * i / 60.0;
  return t;
}

TEST(FinalTrajectory, LoopEdgePullsADriftedChainBack) {
  const Eigen::Isometry3d yaw_error(Eigen::AngleAxisd(0.05 * M_PI / 180, Eigen::Vector3d::UnitY()));
  Information6d per_inlier = Information6d::Identity();
  per_inlier.bottomRightCorner<3, 3>() *= 100;
  const auto feed = [&](AbsoluteTrajectory& t) {
    Eigen::Isometry3d tracked = circle(0);
    for (int i = 0; i <= 60; ++i) {
      const auto seq = static_cast<std::uint64_t>(i);
      if (i > 0) tracked = tracked * circle(i - 1).inverse() * circle(i) * yaw_error;
      t.add_depth_pose(seq, 0.1 * i, tracked);
      if (i > 0) t.add_depth_information(seq, per_inlier * 1000, 1000);
    }
  };
  const auto worst = [](const std::vector<TrajectorySample>& out) {
    double w = 0;
    for (const auto& s : out)
      w = std::max(w,
                   (s.T_world_camera.translation() - circle(static_cast<int>(s.seq)).translation()).norm());
    return w;
  };
  AbsoluteTrajectory depth_only;
  feed(depth_only);
  FinalReport rep;
  const double drift = worst(depth_only.recompose_final(&rep));
  EXPECT_GT(drift, 0.05);
  EXPECT_EQ(rep.loop_edges, 0);

  AbsoluteTrajectory closed;
  feed(closed);
  const Eigen::Isometry3d T_0_60 = circle(0).inverse() * circle(60);
  EXPECT_FALSE(closed.add_loop(60, 0, T_0_60, Information6d::Identity() * 1000, 1000));  // ref after cur
  EXPECT_FALSE(closed.add_loop(0, 60, T_0_60, Information6d::Zero(), 1000));             // no information
  ASSERT_TRUE(closed.add_loop(0, 60, T_0_60, per_inlier * 1000, 1000));
  const auto out = closed.recompose_final(&rep);
  ASSERT_EQ(out.size(), 61u);
  EXPECT_LT(worst(out), 0.5 * drift) << worst(out) << " vs " << drift << ": " << rep.summary();
  const Eigen::Isometry3d loop = out[0].T_world_camera.inverse() * out[60].T_world_camera;
  EXPECT_LT((loop.translation() - T_0_60.translation()).norm(), 0.005);
  EXPECT_EQ(rep.loop_edges, 1);
  EXPECT_EQ(rep.result.edges_by_kind.at("loop"), std::make_pair(1, 0));
  ASSERT_EQ(rep.loops.size(), 1u);
  EXPECT_NE(rep.loops[0].find("loop 0->60: "), std::string::npos) << rep.loops[0];
  EXPECT_NE(rep.summary().find("1 loop edges"), std::string::npos) << rep.summary();

  Eigen::Isometry3d off = T_0_60;
  off.translation() += Eigen::Vector3d(0.5, 0, 0);
  AbsoluteTrajectory gated;  // the consistency gate refuses it
  feed(gated);
  ASSERT_TRUE(gated.add_loop(0, 60, off, per_inlier * 1000, 1000));
  const auto refused = gated.recompose_final(&rep);
  EXPECT_EQ(rep.loop_edges, 0);
  EXPECT_EQ(rep.loop_edges_refused, 1);
  ASSERT_EQ(rep.refusals.size(), 1u);
  EXPECT_NE(rep.refusals[0].find("refused"), std::string::npos) << rep.refusals[0];
  for (std::size_t i = 0; i < refused.size(); ++i)
    EXPECT_LT((refused[i].T_world_camera.matrix() - depth_only.depth_pose(i)->matrix()).norm(), 1e-9) << i;

  TrajectoryOptions no_gate;  // without the gate the robust loss down-weights it
  no_gate.loop_gate_p = 0;
  AbsoluteTrajectory wrong(no_gate);
  feed(wrong);
  ASSERT_TRUE(wrong.add_loop(0, 60, off, per_inlier * 1000, 1000));
  const auto kept = wrong.recompose_final(&rep);
  EXPECT_EQ(rep.result.edges_by_kind.at("loop"), std::make_pair(1, 1));  // down-weighted
  for (std::size_t i = 0; i < kept.size(); ++i)
    EXPECT_LT((kept[i].T_world_camera.translation() - depth_only.depth_pose(i)->translation()).norm(), 0.02)
        << i;
}

// Depth tracking slides 3 cm per frame along its weak axis (x) over frames 5-8; feature
// motions from each keyframe (every 4th frame) to the frames after it carry the true
// translation and a rotation 1 degree off. The feature edges are translation-only: the
// final poses take x from them and the rotation from depth.
TEST(FinalTrajectory, FeatureEdgesPlaceFramesWhereDepthSlid) {
  const auto slip = [](int i) { return 0.03 * std::clamp(i - 4, 0, 4); };
  Information6d per_inlier = corridor_information() * 1e-6;  // x: 1 km, else 1 m / 1 rad per inlier
  const auto feed = [&](AbsoluteTrajectory& t) {
    for (int i = 0; i <= 12; ++i) {
      Eigen::Isometry3d tracked = truth(i);
      tracked.translation() -= truth(i).linear() * Eigen::Vector3d(slip(i), 0, 0);
      t.add_depth_pose(static_cast<std::uint64_t>(i), 0.1 * i, tracked);
      if (i > 0) t.add_depth_information(static_cast<std::uint64_t>(i), per_inlier * 1000, 1000);
    }
  };
  AbsoluteTrajectory depth_only, with_features;
  feed(depth_only);
  feed(with_features);
  const Eigen::Isometry3d rot_error(Eigen::AngleAxisd(M_PI / 180, Eigen::Vector3d::UnitZ()));
  Information6d points = Information6d::Identity() * 200;  // 200 pairs: rotation and translation
  EXPECT_FALSE(with_features.add_feature_motion(4, 2, truth(4), points, 200, 0.003));  // ref after cur
  EXPECT_FALSE(with_features.add_feature_motion(0, 2, truth(2), Information6d::Zero(), 200, 0.003));
  for (int k : {0, 4, 8})
    for (int i = k + 1; i <= k + 4; ++i)
      ASSERT_TRUE(
          with_features.add_feature_motion(static_cast<std::uint64_t>(k), static_cast<std::uint64_t>(i),
                                           truth(k).inverse() * truth(i) * rot_error, points, 200, 0.003));
  FinalReport rep;
  const auto slid = depth_only.recompose_final(&rep);
  const auto out = with_features.recompose_final(&rep);
  ASSERT_EQ(out.size(), 13u);
  EXPECT_GT((slid[8].T_world_camera.translation() - truth(8).translation()).norm(), 0.1);
  for (int i = 0; i <= 12; ++i) {
    const Eigen::Isometry3d d = truth(i).inverse() * out[static_cast<std::size_t>(i)].T_world_camera;
    EXPECT_LT(d.translation().norm(), 0.01) << i << ": " << rep.summary();
    EXPECT_LT(Eigen::AngleAxisd(d.linear()).angle() * 180 / M_PI, 0.05) << i;
  }
  EXPECT_EQ(rep.feature_edges, 12);
  EXPECT_EQ(rep.feature_edges_refused, 0);
  EXPECT_NE(rep.summary().find("12 feature edges (0 refused"), std::string::npos) << rep.summary();
  const std::string json = trajectory_report(rep, with_features).json;
  EXPECT_NE(json.find("\"feature_edges\": 12, \"feature_edges_refused\": 0"), std::string::npos) << json;
}

// Depth tracking is exact; the feature motions carry the true translation plus 3 cm
// along y. Where ICP observes y (the corridor information: only x is weak) the edges act
// on x alone and y keeps depth's; with degenerate_share 1 they pull y off. Where
// ICP observes every direction, the edges are left out and the poses are depth's. (With
// share 1 the gate is open on every translation; it is also switched off there.)
TEST(FinalTrajectory, FeatureEdgesActOnlyWhereDepthIsDegenerate) {
  const auto run = [](const Information6d& per_inlier, double share, FinalReport& rep) {
    TrajectoryOptions o;
    o.degenerate_share = share;
    o.feature_gate_p = share < 1 ? 1e-3 : 0;
    AbsoluteTrajectory t(o);
    for (int i = 0; i <= 12; ++i) {
      t.add_depth_pose(static_cast<std::uint64_t>(i), 0.1 * i, truth(i));
      if (i > 0) t.add_depth_information(static_cast<std::uint64_t>(i), per_inlier * 1000, 1000);
    }
    for (int i = 0; i <= 12; ++i) t.add_ground_truth(static_cast<std::uint64_t>(i), truth(i));
    const Information6d points = Information6d::Identity() * 200;
    for (int k : {0, 4, 8})
      for (int i = k + 1; i <= k + 4; ++i) {
        Eigen::Isometry3d m = truth(k).inverse() * truth(i);
        m.translation().y() += 0.03;
        EXPECT_TRUE(t.add_feature_motion(static_cast<std::uint64_t>(k), static_cast<std::uint64_t>(i), m,
                                         points, 200, 0.003));
      }
    return t.recompose_final(&rep);
  };
  const auto worst_y = [](const std::vector<TrajectorySample>& out) {
    double worst = 0;
    for (std::size_t i = 0; i < out.size(); ++i)
      worst = std::max(
          worst, std::abs((truth(static_cast<int>(i)).inverse() * out[i].T_world_camera).translation().y()));
    return worst;
  };
  FinalReport rep;
  const auto weak_x = run(corridor_information() * 1e-6, 0.03, rep);
  EXPECT_EQ(rep.feature_edges, 12) << rep.summary();
  EXPECT_EQ(rep.feature_edges_depth_observed, 0);
  EXPECT_EQ(rep.depth_weak_alignments, 12);
  EXPECT_LT(rep.depth_weakest_share, 1e-6);
  EXPECT_LT(worst_y(weak_x), 1e-3) << rep.summary();
  ASSERT_EQ(rep.gt_edge_errors.count("feature edges"), 1u) << rep.summary();  // the motions' own error
  EXPECT_NEAR(rep.gt_edge_errors.at("feature edges").translation_m.at(5), 0.03, 1e-9);
  EXPECT_NE(rep.summary().find("against the ground truth: feature edges (12): translation median 30.0 mm"),
            std::string::npos)
      << rep.summary();
  const auto every_direction = run(corridor_information() * 1e-6, 1.0, rep);
  EXPECT_EQ(rep.feature_edges, 12);
  EXPECT_GT(worst_y(every_direction), 5e-3) << rep.summary();
  const auto observed = run(Information6d::Identity(), 0.03, rep);
  EXPECT_EQ(rep.feature_edges, 0);
  EXPECT_EQ(rep.feature_edges_depth_observed, 12);
  EXPECT_EQ(rep.depth_weak_alignments, 0);
  EXPECT_NEAR(rep.depth_weakest_share, 1.0 / 3, 1e-9);
  EXPECT_NE(rep.summary().find("12 left out where depth observes every direction"), std::string::npos)
      << rep.summary();
  for (std::size_t i = 0; i < observed.size(); ++i)
    EXPECT_LT((observed[i].T_world_camera.matrix() - truth(static_cast<int>(i)).matrix()).norm(), 1e-9) << i;
}

// The diagnostic: depth tracking drifts in rotation, the colour chain's rotations carry
// an error of their own (0.5 deg per keyframe about z). With the ground truth's relative
// rotations in the colour edges instead, the final rotations follow the truth, and the
// report counts every edge that took one.
TEST(FinalTrajectory, DiagnosticTakesTheColourRotationsFromTheGroundTruth) {
  const auto feed = [](AbsoluteTrajectory& t) {
    for (int i = 0; i <= 30; ++i) {
      const auto seq = static_cast<std::uint64_t>(i);
      const Eigen::Isometry3d drift(Eigen::AngleAxisd(0.002 * i, Eigen::Vector3d::UnitY()));
      t.add_depth_pose(seq, 0.1 * i, truth(i) * drift);
      t.add_ground_truth(seq, truth(i));
      if (i > 0) t.add_depth_information(seq, Information6d::Identity() * 10, 1000);  // 1.7 deg / frame
      if (i % 6 == 0) {
        const Eigen::Isometry3d bias(Eigen::AngleAxisd(0.5 * M_PI / 180 * (i / 6), Eigen::Vector3d::UnitZ()));
        t.add_keyframe(seq, truth(0).inverse() * truth(i) * bias, "sfm/0");
      }
    }
    SfmToWorld s;
    s.T_world_sfm = truth(0);
    t.set_registration(30, "sfm/0", s);
  };
  TrajectoryOptions o;
  o.colour_gate_p = 0;  // the biased chain is not refused: the diagnostic replaces its rotations
  o.colour_weight_rounds = 0;
  const auto worst_rotation_deg = [](const std::vector<TrajectorySample>& out) {
    double worst = 0;
    for (const auto& s : out)
      worst = std::max(
          worst,
          Eigen::AngleAxisd((truth(static_cast<int>(s.seq)).inverse() * s.T_world_camera).linear()).angle() *
              180 / M_PI);
    return worst;
  };
  AbsoluteTrajectory as_measured(o);
  feed(as_measured);
  FinalReport rep;
  const double measured = worst_rotation_deg(as_measured.recompose_final(&rep));
  EXPECT_EQ(rep.colour_rotations_from_gt, 0);
  // Each colour edge is about 0.5 deg off, against the isotropic 0.5 deg colour sigma:
  // its normalised squared error per axis is (error / sigma)^2 / 3. Depth tracking over
  // the same spans gets one per edge too, from its own covariance.
  const auto& colour = rep.gt_edge_errors.at("colour edges");
  ASSERT_EQ(colour.rotation_nees.size(), 5u) << rep.gt_summary();
  for (std::size_t k = 0; k < colour.rotation_nees.size(); ++k) {
    const double ratio = colour.rotation_deg[k] / o.colour_sigma_deg;
    EXPECT_NEAR(colour.rotation_nees[k], ratio * ratio / 3, 1e-9) << k;
    EXPECT_NEAR(colour.rotation_deg[k], 0.5, 0.1) << k;
  }
  const auto& depth = rep.gt_edge_errors.at("depth tracking over their spans");
  ASSERT_EQ(depth.rotation_nees.size(), 5u) << rep.gt_summary();
  for (const double x : depth.rotation_nees) EXPECT_GT(x, 0);
  EXPECT_NE(rep.gt_summary().find("rotation error / its sigma squared per axis: mean"), std::string::npos)
      << rep.gt_summary();
  o.diagnostic_gt_colour_rotation = true;
  AbsoluteTrajectory from_gt(o);
  feed(from_gt);
  const double oracle = worst_rotation_deg(from_gt.recompose_final(&rep));
  EXPECT_EQ(rep.colour_rotations_from_gt, 5) << rep.summary();
  EXPECT_NE(rep.summary().find("5 colour edge rotations taken from the ground truth"), std::string::npos)
      << rep.summary();
  EXPECT_GT(measured, 1.0);  // the chain's bias reaches 2.5 deg, the depth drift 3.4 deg
  EXPECT_LT(oracle, 0.5 * measured);
}

TEST(ChiSquare, QuantilesMatchTheTables) {
  EXPECT_NEAR(chi_square_quantile(6, 1e-3), 22.458, 0.3);
  EXPECT_NEAR(chi_square_quantile(6, 0.05), 12.592, 0.15);
  EXPECT_NEAR(chi_square_quantile(60, 1e-3), 99.607, 0.5);
}

}  // namespace
}  // namespace rgbdflow::mapping
