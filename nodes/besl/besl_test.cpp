// The besl node through its plugin: registration of a synthetic window with known
// transform (the window and scale as pauta's algorithm gives them), and the report.
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/rigid/testing/synthetic_sets.hpp"
#include "rgbdflow/scale/scale_window.hpp"

namespace rgbdflow {
namespace {

Header header(std::uint64_t seq) {
  Header h;
  h.seq = seq;
  return h;
}

TEST(BeslNode, RegistersTheWindowAndReportsTable2) {
  const Eigen::Isometry3d T = mapping::test::some_transform();
  const auto s = mapping::test::make_sets(400, 0.3, 1.8, T, 31);
  TiePoints tp;  // keyframe pair (0, 5), the chain's first
  tp.sfm = s.sfm;
  tp.depth = s.depth;
  tp.ref_seq = 0;
  tp.cur_seq = 5;
  tp.sfm_frame = "sfm/0";
  mapping::ScaleWindow pauta({}, {});
  const auto r = pauta.add(tp);
  ASSERT_TRUE(r && r->scale.valid);
  const TiePoints window = r->tie_points;
  const ScaleEstimate scale = r->scale;

  Harness besl("besl", {{"thresholds_m", std::vector<double>{0.2, 0.05}}});
  besl.push("tie_points", window, header(5));
  besl.push("scale", scale, header(5));
  besl.run();
  const auto regs = besl.outputs<Registration>("registration");
  ASSERT_EQ(regs.size(), 1u);
  ASSERT_TRUE(regs[0]->valid) << regs[0]->status;
  const Eigen::Isometry3d truth = T;
  EXPECT_LT((regs[0]->T_depth_sfm.translation() - truth.translation()).norm(), 1e-6);
  const auto reports = besl.outputs<Report>("report");
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0]->name, "registration");
  EXPECT_NE(reports[0]->markdown.find("| Threshold (m) | Iteration | Check points |"), std::string::npos);
  EXPECT_NE(reports[0]->json.find("\"iterations\""), std::string::npos);
}

TEST(BeslNode, EmptyThresholdListIsRefusedByTheStaticCheck) {
  EXPECT_ANY_THROW(Harness("besl", {{"thresholds_m", std::vector<double>{}}}));
  EXPECT_ANY_THROW(Harness("besl", {{"thresholds_m", std::vector<double>{0.1, -0.05}}}));
}

TEST(BeslNode, NoInputGivesAReportThatSaysSo) {
  Harness besl("besl", {{"report_name", std::string("reg")}});
  besl.run();
  const auto reports = besl.outputs<Report>("report");
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0]->name, "reg");
  EXPECT_NE(reports[0]->markdown.find("No tie points reached the registration."), std::string::npos);
}

}  // namespace
}  // namespace rgbdflow
