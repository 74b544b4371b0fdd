// Registration of a scaled tie-point window and its Table-2 report, on plain types.
#include "rgbdflow/rigid/registration.hpp"

#include <gtest/gtest.h>

#include "rgbdflow/rigid/testing/synthetic_sets.hpp"

namespace rgbdflow::mapping {
namespace {

TEST(Registration, ScaledTiePointsAreRegisteredAndReported) {
  const Eigen::Isometry3d T = test::some_transform();
  const auto s = test::make_sets(300, 0.2, 1.6, T, 41);
  TiePoints ties;
  ties.sfm = s.sfm;
  ties.depth = s.depth;
  ties.sfm_frame = "sfm/4";
  ScaleEstimate scale;
  scale.scale = 1.6;
  scale.valid = true;
  scale.ratios_used = 8000;
  const RegistrationRecord rec = register_tie_points(ties, scale, {});
  ASSERT_TRUE(rec.registration.valid) << rec.registration.status;
  EXPECT_DOUBLE_EQ(rec.registration.scale, 1.6);
  EXPECT_LT((rec.registration.T_depth_sfm.translation() - T.translation()).norm(), 1e-6);
  EXPECT_EQ(rec.final_points, 240);
  EXPECT_LT(rec.final_rms_m, 1e-9);
  EXPECT_EQ(rec.pairs, 300u);
  ASSERT_FALSE(rec.registration.iterations.empty());
  EXPECT_EQ(rec.registration.iterations.back().check_points, 240);

  const Report rep = registration_report("reg", &rec);
  EXPECT_EQ(rep.name, "reg");
  EXPECT_NE(rep.markdown.find("| Threshold (m) | Iteration | Check points |"), std::string::npos);
  EXPECT_NE(rep.markdown.find("in SFM frame `sfm/4`"), std::string::npos);
  EXPECT_NE(rep.json.find("\"final_points\": 240"), std::string::npos) << rep.json;
  // One Markdown row per iteration.
  std::size_t rows = 0;
  for (std::size_t p = rep.markdown.find("\n| 0."); p != std::string::npos;
       p = rep.markdown.find("\n| 0.", p + 1))
    ++rows;
  EXPECT_EQ(rows, rec.registration.iterations.size());
}

TEST(Registration, InvalidScaleAndNoInputAreExplained) {
  ScaleEstimate scale;
  scale.status = "too few ratios";
  const RegistrationRecord rec = register_tie_points({}, scale, {});
  EXPECT_FALSE(rec.registration.valid);
  EXPECT_EQ(rec.registration.status, "no scale: too few ratios");
  const Report none = registration_report("registration", nullptr);
  EXPECT_NE(none.markdown.find("No tie points reached the registration."), std::string::npos);
  EXPECT_NE(none.json.find("\"valid\": false"), std::string::npos);
}

}  // namespace
}  // namespace rgbdflow::mapping
