// Node tests of box dimensioning through the real plugins: synthetic_rgbd (boxes
// scene, 640x360 depth / 960x540 colour) produces the frames, box_measure measures,
// box_log writes CSV/JSON. Checks the stationarity wait, that a moving box is never
// measured, that each bad input is a counted status, and the log files.
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"

using rgbdflow::BoxMeasurement;
using rgbdflow::BoxStatus;
using rgbdflow::Harness;
using rgbdflow::ParamValue;
using I = std::int64_t;

namespace {

struct LineRun {
  std::vector<rgbdflow::Packet> frames;
  std::vector<std::shared_ptr<const rgbdflow::SyntheticTruth>> truth;
  std::vector<std::shared_ptr<const BoxMeasurement>> out;
};

constexpr int kEmpty = 6, kMove = 4;

LineRun run_line(int frames, I still_frames, const std::string& mode, double still_time_s, int width = 640) {
  LineRun r;
  Harness src("synthetic_rgbd", {{"scene", std::string("boxes")},
                                 {"frames", I{frames}},
                                 {"width", I{width}},
                                 {"height", I{width * 9 / 16}},
                                 {"color_width", I{width * 3 / 2}},
                                 {"color_height", I{width * 27 / 32}},
                                 {"box_empty_frames", I{kEmpty}},
                                 {"box_move_frames", I{kMove}},
                                 {"box_still_frames", still_frames},
                                 {"box_mode", mode}});
  src.run();
  r.frames = src.packets("frame");
  r.truth = src.outputs<rgbdflow::SyntheticTruth>("truth");
  Harness h("box_measure", {{"still_time_s", still_time_s}, {"min_object_px", I{width >= 640 ? 400 : 100}}});
  for (const auto& p : r.frames) h.push_packet("frame", p);
  h.run();
  r.out = h.outputs<BoxMeasurement>("measurement");
  return r;
}

/// Stamp of the first frame in which box cycle `id` is stationary.
double first_still_stamp(const LineRun& r, int id) {
  for (std::size_t i = 0; i < r.truth.size(); ++i)
    for (const auto& b : r.truth[i]->boxes)
      if (b.id == id && b.stationary) return r.frames[i].header().stamp_s();
  return -1;
}

}  // namespace

TEST(BoxMeasureNode, WaitsForStillnessThenMeasuresEachBoxOnce) {
  // Two cycles of 6 empty + 4 in + 16 still + 4 out frames at 30 Hz; still_time 0.3 s.
  const double still_time = 0.3;
  const LineRun r = run_line(60, 16, "single", still_time);
  ASSERT_EQ(r.out.size(), 2u);
  for (int id = 0; id < 2; ++id) {
    const auto& m = *r.out[static_cast<std::size_t>(id)];
    ASSERT_EQ(m.status, BoxStatus::kOk) << m.detail;
    EXPECT_EQ(m.status_name, "ok");
    EXPECT_EQ(m.object_index, id);
    // Not before the object has been still for still_time (and not much later).
    const double t0 = first_still_stamp(r, id);
    EXPECT_GE(m.stamp_s, t0 + still_time - 1e-6);
    EXPECT_LE(m.stamp_s, t0 + still_time + 0.07);
    // Within tolerance of the truth.
    const auto seq = static_cast<std::size_t>(m.seq);
    ASSERT_FALSE(r.truth[seq]->boxes.empty());
    const Eigen::Vector3d truth_mm = r.truth[seq]->boxes[0].size_m * 1e3;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(m.dims_mm[i], truth_mm[i], 1.0) << "dim " << i;
      EXPECT_NEAR(m.depth_only_dims_mm[i], truth_mm[i], 2.0) << "dim " << i;
      EXPECT_GT(m.sigma_mm[i], 0.0);
    }
    EXPECT_TRUE(m.colour_refined);
    EXPECT_GE(m.frames_averaged, 9);
  }
}

TEST(BoxMeasureNode, AMovingBoxIsNotMeasured) {
  // Held still for 5 frames (0.13 s) only; the node waits for 0.5 s.
  const LineRun r = run_line(25, 5, "single", 0.5, 320);
  ASSERT_EQ(r.out.size(), 1u);
  EXPECT_EQ(r.out[0]->status, BoxStatus::kNotStationary);
  EXPECT_FALSE(r.out[0]->valid());
  EXPECT_EQ(r.out[0]->dims_mm, Eigen::Vector3d::Zero());
}

TEST(BoxMeasureNode, EveryBadInputIsACountedStatusAndTheLogHasThem) {
  // Mixed cycles: single, pair, single, border, single, non-box (6 x 24 frames).
  const LineRun r = run_line(144, 10, "mixed", 0.2, 320);
  std::map<std::string, int> counts;
  for (const auto& m : r.out) ++counts[m->status_name];
  EXPECT_EQ(counts["ok"], 3);
  EXPECT_EQ(counts["multiple_objects"], 1);
  EXPECT_EQ(counts["touching_border"], 1);
  EXPECT_EQ(counts["not_a_box"], 1);
  for (const auto& m : r.out)
    if (!m->valid()) {
      EXPECT_EQ(m->dims_mm, Eigen::Vector3d::Zero()) << m->status_name;
    }

  const auto dir = std::filesystem::temp_directory_path() / "rgbdflow_box_log_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    Harness log("box_log", {}, dir.string());
    for (const auto& m : r.out) log.push("measurement", m);
    log.run();
  }
  std::ifstream csv(dir / "boxes.csv");
  std::string line;
  int rows = 0, border_rows = 0;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("object,seq,stamp_s,status,length_mm", 0), 0u);
  while (std::getline(csv, line)) {
    ++rows;
    if (line.find(",touching_border,") != std::string::npos) ++border_rows;
  }
  EXPECT_EQ(rows, static_cast<int>(r.out.size()));
  EXPECT_EQ(border_rows, 1);
  std::ifstream js(dir / "boxes.json");
  std::stringstream ss;
  ss << js.rdbuf();
  EXPECT_NE(ss.str().find("\"not_a_box\": 1"), std::string::npos) << ss.str().substr(0, 400);
}

TEST(BoxMeasureNode, NoPlatformIsReported) {
  // Depth range ends before the platform: the learning frames hold no plane.
  Harness src("synthetic_rgbd", {{"scene", std::string("boxes")},
                                 {"frames", I{6}},
                                 {"width", I{320}},
                                 {"height", I{180}},
                                 {"color_width", I{480}},
                                 {"color_height", I{270}},
                                 {"depth_max_m", 0.2}});
  src.run();
  Harness h("box_measure", {{"background_frames", I{3}}});
  for (const auto& p : src.packets("frame")) h.push_packet("frame", p);
  h.run();
  const auto out = h.outputs<BoxMeasurement>("measurement");
  ASSERT_EQ(out.size(), 2u);  // twice 3 learning frames, both without a platform
  for (const auto& m : out) EXPECT_EQ(m->status, BoxStatus::kNoPlatform);
  EXPECT_EQ(h.warnings().size(), 2u);
}
