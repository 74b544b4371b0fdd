// box_log through its real plugin (rgbdflow::Harness): one CSV row and one JSON record
// per measurement, dimensions only for valid ones, the status counts, "" = no file.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io_test_util.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"

namespace {

using rgbdflow::BoxMeasurement;
using rgbdflow::BoxStatus;
using rgbdflow::Harness;
using rgbdflow::test::TempDir;

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

BoxMeasurement measurement(int object, BoxStatus status, const char* name, const std::string& detail) {
  BoxMeasurement m;
  m.object_index = object;
  m.status = status;
  m.status_name = name;
  m.detail = detail;
  m.seq = static_cast<std::uint64_t>(10 + object);
  m.stamp_s = 0.5 * object;
  if (m.valid()) {
    m.dims_mm = {300, 200, 100.25};
    m.sigma_mm = {1, 1, 0.5};
    m.depth_only_dims_mm = {301, 199, 100};
    m.depth_only_sigma_mm = {2, 2, 1};
    m.colour_refined = true;
    m.frames_averaged = 8;
  }
  return m;
}

TEST(BoxLogNode, WritesOneRowAndRecordPerMeasurementAndCountsStatuses) {
  TempDir tmp;
  {
    Harness h("box_log", {}, tmp.path());
    h.push("measurement", measurement(0, BoxStatus::kOk, "ok", "fill 0.97"));
    h.push("measurement", measurement(1, BoxStatus::kMultipleObjects, "multiple_objects", "2 \"objects\""));
    h.push("measurement", measurement(2, BoxStatus::kOk, "ok", ""));
    h.run();
  }
  const auto csv = lines(tmp.file("boxes.csv"));
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_EQ(csv[0].rfind("object,seq,stamp_s,status,length_mm,width_mm,height_mm,", 0), 0u) << csv[0];
  EXPECT_EQ(
      csv[1],
      "0,10,0.000,ok,300.000,200.000,100.250,1.000,1.000,0.500,301.000,199.000,100.000,2.000,2.000,1.000,"
      "1,8,\"fill 0.97\"");
  EXPECT_EQ(csv[2], "1,11,0.500,multiple_objects,,,,,,,,,,,,,,0,\"2 \"\"objects\"\"\"")
      << "no dimensions for an invalid status; quotes doubled";

  std::ifstream js(tmp.file("boxes.json"));
  const nlohmann::json j = nlohmann::json::parse(js);
  EXPECT_EQ(j["events"], 3);
  EXPECT_EQ(j["counts"]["ok"], 2);
  EXPECT_EQ(j["counts"]["multiple_objects"], 1);
  EXPECT_EQ(j["counts"]["not_a_box"], 0) << "every status is counted, also when absent";
  ASSERT_EQ(j["measurements"].size(), 3u);
  EXPECT_DOUBLE_EQ(j["measurements"][0]["dims_mm"][2].get<double>(), 100.25);
  EXPECT_FALSE(j["measurements"][1].contains("dims_mm"));
  EXPECT_EQ(j["measurements"][1]["detail"], "2 \"objects\"");
}

TEST(BoxLogNode, EmptyFileNameWritesNoFileAndPathsAreUnderTheOutputDir) {
  TempDir tmp;
  {
    Harness h("box_log", {{"csv", std::string("")}, {"json", std::string("log/b.json")}}, tmp.path());
    h.push("measurement", measurement(0, BoxStatus::kOk, "ok", ""));
    h.run();
  }
  EXPECT_FALSE(std::filesystem::exists(tmp.file("boxes.csv")));
  EXPECT_TRUE(std::filesystem::exists(tmp.file("log/b.json")));
}

TEST(BoxLogNode, AnUnwritableFileIsADataErrorNamingTheNode) {
  TempDir tmp;
  rgbdflow::test::write_text(tmp.file("plain"), "a file, not a directory");
  Harness h("box_log", {{"csv", std::string("plain/boxes.csv")}, {"json", std::string("")}}, tmp.path());
  h.push("measurement", measurement(0, BoxStatus::kOk, "ok", ""));
  try {
    h.run();
    FAIL() << "expected a DataError";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("plain/boxes.csv"), std::string::npos) << e.what();
  }
}

}  // namespace
