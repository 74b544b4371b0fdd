// The colour-motion chain sift -> matcher -> five_point -> triangulation, each node
// through its real plugin with rgbdflow::Harness, on ray-cast frames with known motion.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/sfm/testing/colour_frames.hpp"
#include "rgbdflow/sfm/testing/synthetic_pair.hpp"
#include "camera_header.hpp"

namespace rgbdflow {

using test::camera_header;
namespace {

using colour::testing::colour_truth;
using colour::testing::direction_error_deg;
using colour::testing::render;
using colour::testing::rotation_error_deg;

using Inputs = std::vector<std::pair<std::string, std::vector<Packet>>>;

struct NodeRun {
  std::map<std::string, std::vector<Packet>> out;
  std::vector<std::string> warnings;
};

NodeRun run_node(const std::string& type, const std::map<std::string, ParamValue>& params,
                 const Inputs& inputs, const std::vector<std::string>& outputs) {
  Harness h(type, params);
  for (const auto& [port, packets] : inputs)
    for (const auto& p : packets) h.push_packet(port, p);
  h.run();
  NodeRun r;
  for (const auto& o : outputs) r.out[o] = h.packets(o);
  r.warnings = h.warnings();
  return r;
}

std::vector<Packet> frame_packets(const std::vector<RgbdFrame>& frames) {
  std::vector<Packet> p;
  for (const auto& f : frames)
    p.push_back(make_packet<RgbdFrame>(camera_header(f.index), std::make_shared<const RgbdFrame>(f)));
  return p;
}

std::vector<Packet> sift(const std::vector<RgbdFrame>& frames) {
  return run_node("sift", {}, {{"frame", frame_packets(frames)}}, {"features"}).out["features"];
}

std::vector<Packet> match(const std::vector<Packet>& features, std::int64_t max_gap) {
  return run_node("matcher", {{"keyframe_max_gap", max_gap}, {"keyframe_share", 0.05}},
                  {{"features", features}}, {"matches"})
      .out["matches"];
}

NodeRun five_point(const std::vector<Packet>& matches, const std::vector<Packet>& priors = {},
                   const std::map<std::string, ParamValue>& params = {}) {
  Inputs in{{"matches", matches}};
  if (!priors.empty()) in.push_back({"prior", priors});
  return run_node("five_point", params, in, {"pose", "inliers"});
}

class ColourNodes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    frames_ = new std::vector<RgbdFrame>(render(7));
    features_ = new std::vector<Packet>(sift(*frames_));
    matches_ = new std::vector<Packet>(match(*features_, 3));
  }
  static void TearDownTestSuite() {
    delete frames_;
    delete features_;
    delete matches_;
  }
  static std::vector<RgbdFrame>* frames_;
  static std::vector<Packet>* features_;
  static std::vector<Packet>* matches_;
};
std::vector<RgbdFrame>* ColourNodes::frames_ = nullptr;
std::vector<Packet>* ColourNodes::features_ = nullptr;
std::vector<Packet>* ColourNodes::matches_ = nullptr;

TEST_F(ColourNodes, KnownMotionRecovered) {
  const NodeRun r = five_point(*matches_);
  const auto& poses = r.out.at("pose");
  ASSERT_EQ(poses.size(), 7u);
  int valid = 0;
  for (const auto& p : poses) {
    const auto pose = p.as<RelativePose>();
    EXPECT_TRUE(pose->up_to_scale);
    if (pose->cur_seq == 1 || pose->cur_seq == 2) {
      EXPECT_FALSE(pose->valid);
      EXPECT_EQ(pose->status, "not a keyframe");
    }
    if (!pose->valid) continue;
    ++valid;
    const Eigen::Isometry3d truth = colour_truth(*frames_, pose->ref_seq, pose->cur_seq);
    std::printf("pair %llu->%llu: rotation error %.4f deg, direction error %.3f deg, %d inliers, %s\n",
                static_cast<unsigned long long>(pose->ref_seq),
                static_cast<unsigned long long>(pose->cur_seq),
                rotation_error_deg(pose->T_ref_cur.rotation(), truth.rotation()),
                direction_error_deg(pose->T_ref_cur.translation(), truth.translation()), pose->inliers,
                pose->status.c_str());
    EXPECT_LT(rotation_error_deg(pose->T_ref_cur.rotation(), truth.rotation()), 0.1) << pose->cur_seq;
    EXPECT_LT(direction_error_deg(pose->T_ref_cur.translation(), truth.translation()), 1.0) << pose->cur_seq;
    EXPECT_NEAR(pose->T_ref_cur.translation().norm(), 1.0, 1e-9);
    EXPECT_GT(pose->inliers, 100);
  }
  EXPECT_EQ(valid, 2);
}

TEST_F(ColourNodes, HalfOutlierMatchesRejected) {
  auto m = std::make_shared<Matches>(*(*matches_)[3].as<Matches>());
  ASSERT_TRUE(m->keyframe);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> any(0, static_cast<int>(m->cur->size()) - 1);
  std::set<std::pair<int, int>> injected;
  for (std::size_t i = 0; i < m->matches.size(); i += 2) {
    m->matches[i].cur = any(rng);
    injected.insert({m->matches[i].ref, m->matches[i].cur});
  }
  const std::vector<Packet> in{make_packet<Matches>(camera_header(3), m)};
  const NodeRun r = five_point(in);
  const auto pose = r.out.at("pose")[0].as<RelativePose>();
  ASSERT_TRUE(pose->valid) << pose->status;
  const Eigen::Isometry3d truth = colour_truth(*frames_, 0, 3);
  std::printf("50%% outliers: rotation error %.4f deg, direction error %.3f deg, %d inliers\n",
              rotation_error_deg(pose->T_ref_cur.rotation(), truth.rotation()),
              direction_error_deg(pose->T_ref_cur.translation(), truth.translation()), pose->inliers);
  EXPECT_LT(rotation_error_deg(pose->T_ref_cur.rotation(), truth.rotation()), 0.1);
  EXPECT_LT(direction_error_deg(pose->T_ref_cur.translation(), truth.translation()), 1.0);
  const auto inl = r.out.at("inliers")[0].as<Matches>();
  int kept = 0;
  for (const auto& x : inl->matches) kept += injected.count({x.ref, x.cur}) ? 1 : 0;
  EXPECT_LT(kept, static_cast<int>(injected.size()) / 50);
  EXPECT_EQ(static_cast<int>(inl->matches.size()), pose->inliers);

  // The same with the metric ICP prior (truth, depth camera): rejected before RANSAC.
  RelativePose prior;
  prior.ref_seq = 0;
  prior.cur_seq = 3;
  prior.T_ref_cur = frames_->at(0).T_world_camera_gt->inverse() * *frames_->at(3).T_world_camera_gt;
  const NodeRun rp = five_point(
      in, {make_packet<RelativePose>(camera_header(3), std::make_shared<const RelativePose>(prior))});
  const auto pp = rp.out.at("pose")[0].as<RelativePose>();
  ASSERT_TRUE(pp->valid) << pp->status;
  const auto pos = pp->status.find("prior rejected ");
  ASSERT_NE(pos, std::string::npos) << pp->status;
  const int rejected = std::stoi(pp->status.substr(pos + 15));
  EXPECT_GT(rejected, static_cast<int>(injected.size()) * 8 / 10);
  EXPECT_LT(rotation_error_deg(pp->T_ref_cur.rotation(), truth.rotation()), 0.1);
}

TEST_F(ColourNodes, PerFramePriorsAreChainedToTheKeyframe) {
  // ICP-like per-frame priors (ref = previous frame) with a wrong prior on the
  // keyframe pair would reject nearly everything; the chained truth rejects little.
  std::vector<Packet> priors;
  for (int i = 1; i < 7; ++i) {
    RelativePose p;
    p.ref_seq = static_cast<std::uint64_t>(i - 1);
    p.cur_seq = static_cast<std::uint64_t>(i);
    p.T_ref_cur = frames_->at(i - 1).T_world_camera_gt->inverse() * *frames_->at(i).T_world_camera_gt;
    priors.push_back(
        make_packet<RelativePose>(camera_header(p.cur_seq), std::make_shared<const RelativePose>(p)));
  }
  const NodeRun r = five_point(*matches_, priors);
  for (const auto& p : r.out.at("pose")) {
    const auto pose = p.as<RelativePose>();
    if (pose->cur_seq != 3 && pose->cur_seq != 6) continue;
    ASSERT_TRUE(pose->valid) << pose->status;
    const auto pos = pose->status.find("prior rejected ");
    ASSERT_NE(pos, std::string::npos) << pose->status;
    EXPECT_LT(std::stoi(pose->status.substr(pos + 15)), pose->inliers / 10) << pose->status;
  }
}

TEST_F(ColourNodes, TriangulationPairsSfmWithDepth) {
  const NodeRun fp = five_point(*matches_);
  for (const std::string mode : {"pair", "chained"}) {
    const NodeRun tr =
        run_node("triangulation", {{"sfm_frame", mode}},
                 {{"inliers", fp.out.at("inliers")}, {"pose", fp.out.at("pose")}}, {"tie_points"});
    const auto& tps = tr.out.at("tie_points");
    ASSERT_EQ(tps.size(), 2u) << mode;  // keyframe pairs (0,3) and (3,6) only
    for (const auto& p : tps) {
      const auto tp = p.as<TiePoints>();
      ASSERT_EQ(tp->sfm.size(), tp->depth.size());
      EXPECT_GT(tp->sfm.size(), 100u);
      const auto& ref = frames_->at(tp->ref_seq);
      const Eigen::Isometry3d T_world_color = *ref.T_world_camera_gt * ref.T_color_depth.inverse();
      // Depth points lie on the true planes (z = 2 or 4 in the world).
      int on_plane = 0;
      for (const auto& X : tp->depth) {
        const double z = (*ref.T_world_camera_gt * X).z();
        on_plane += std::min(std::abs(z - 2.0), std::abs(z - 4.0)) < 0.005;
      }
      EXPECT_GT(on_plane, 0.98 * tp->depth.size()) << mode;
      if (mode == "pair") {
        EXPECT_EQ(tp->sfm_frame, "sfm/" + std::to_string(tp->ref_seq));
        // Scaled by the true baseline, SFM points (ref colour frame) match the depth points.
        const double baseline = colour_truth(*frames_, tp->ref_seq, tp->cur_seq).translation().norm();
        // Relative to the depth: the short baselines (6-7 cm at 2-4 m) give ~10 px parallax.
        std::vector<double> err;
        for (std::size_t i = 0; i < tp->sfm.size(); ++i)
          err.push_back(
              (T_world_color * (baseline * tp->sfm[i]) - *ref.T_world_camera_gt * tp->depth[i]).norm() /
              tp->depth[i].norm());
        std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
        std::printf("pair %llu->%llu: median |SFM * true baseline - depth| / range = %.4f\n",
                    static_cast<unsigned long long>(tp->ref_seq),
                    static_cast<unsigned long long>(tp->cur_seq), err[err.size() / 2]);
        EXPECT_LT(err[err.size() / 2], 0.02) << "median relative SFM-depth distance";
        EXPECT_NEAR(tp->T_sfm_cur.translation().norm(), 1.0, 1e-9);
      } else {
        EXPECT_EQ(tp->sfm_frame, "sfm/0");
      }
    }
    if (mode == "chained") {
      // The chain keeps one scale: |t(0->6)| / |t(0->3)| as in the truth.
      const auto a = tps[0].as<TiePoints>(), b = tps[1].as<TiePoints>();
      const double truth = colour_truth(*frames_, 0, 6).translation().norm() /
                           colour_truth(*frames_, 0, 3).translation().norm();
      EXPECT_NEAR(b->T_sfm_cur.translation().norm() / a->T_sfm_cur.translation().norm(), truth, 0.02 * truth);
    }
  }
}

TEST(ColourDegenerate, FewerThanFiveMatches) {
  const auto frames = render(2);
  const auto m = match(sift(frames), 1);
  auto few = std::make_shared<Matches>(*m[1].as<Matches>());
  ASSERT_TRUE(few->keyframe);
  few->matches.resize(4);
  const NodeRun r = five_point({make_packet<Matches>(camera_header(1), few)});
  const auto pose = r.out.at("pose")[0].as<RelativePose>();
  EXPECT_FALSE(pose->valid);
  EXPECT_NE(pose->status.find("fewer than 5"), std::string::npos) << pose->status;
  EXPECT_FALSE(r.out.at("inliers")[0].as<Matches>()->valid);
}

TEST(ColourDegenerate, PureRotation) {
  const auto frames = render(4, /*translate=*/false);
  const NodeRun r = five_point(match(sift(frames), 3));
  const auto pose = r.out.at("pose").back().as<RelativePose>();
  EXPECT_EQ(pose->cur_seq, 3u);
  EXPECT_FALSE(pose->valid);
  EXPECT_NE(pose->status.find("degenerate"), std::string::npos) << pose->status;
}

TEST(ColourDegenerate, NoTexture) {
  const auto frames = render(3, true, /*textured=*/false);
  const NodeRun s = run_node("sift", {}, {{"frame", frame_packets(frames)}}, {"features"});
  EXPECT_EQ(s.warnings.size(), 3u);
  for (const auto& p : s.out.at("features")) EXPECT_EQ(p.as<Features>()->size(), 0u);
  const NodeRun r = five_point(match(s.out.at("features"), 1));
  ASSERT_EQ(r.out.at("pose").size(), 3u);
  for (const auto& p : r.out.at("pose")) {
    EXPECT_FALSE(p.as<RelativePose>()->valid);
    EXPECT_FALSE(p.as<RelativePose>()->status.empty());
  }
  const NodeRun t = run_node("triangulation", {},
                             {{"inliers", r.out.at("inliers")}, {"pose", r.out.at("pose")}}, {"tie_points"});
  EXPECT_TRUE(t.out.at("tie_points").empty());
}

}  // namespace
}  // namespace rgbdflow
