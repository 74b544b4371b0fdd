// `rgbdflow eval`, `rgbdflow calibrate` and `rgbdflow run` of this area's example
// graph, as a user runs them (the real binary): outputs, JSON, exit codes.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io_test_util.hpp"

namespace {

int sh(const std::string& cmd) {
  const int rc = std::system((cmd + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string source_dir() {
  const char* src = std::getenv("RGBDFLOW_SOURCE_DIR");
  return src ? src : RGBDFLOW_DATA_TEST_SOURCE_DIR;
}

TEST(DataCli, EvalWritesJsonAndPlotAndUsesExitCodes) {
  rgbdflow::test::TempDir tmp;
  const std::string v = source_dir() + "/algo/eval/tests/vectors/";
  const std::string bin = RGBDFLOW_CLI;
  ASSERT_EQ(sh(bin + " eval --gt " + v + "gt.txt --est " + v + "est.txt --align sim --json " +
               tmp.file("e.json") + " --plot " + tmp.file("e.png")),
            0);
  nlohmann::json j;
  std::ifstream(tmp.file("e.json")) >> j;
  EXPECT_NEAR(j["ate"]["stats"]["rmse"].get<double>(), 0.009690487605, 1e-9);  // the pinned reference
  EXPECT_EQ(j["ate"]["per_pose"].size(), 88u);
  EXPECT_EQ(j["rpe"]["per_frame"]["translation_m"]["count"].get<int>(), 86);
  EXPECT_GT(std::filesystem::file_size(tmp.file("e.png")), 10000u);
  // --fail-above: rigid ATE 0.21 m > 0.1 m -> exit 3; missing file -> usage error 1.
  EXPECT_EQ(sh(bin + " eval --gt " + v + "gt.txt --est " + v + "est.txt --fail-above 0.1"), 3);
  EXPECT_EQ(sh(bin + " eval --gt " + v + "gt.txt --est /nonexistent.txt"), 1);
  rgbdflow::test::write_text(tmp.file("bad.txt"), "1.0 0 0 0 0 0 0 1\n2.0 0 0\n");
  EXPECT_EQ(sh(bin + " eval --gt " + v + "gt.txt --est " + tmp.file("bad.txt")), 1);
}

TEST(DataCli, RunTumExampleThenEvalGivesZero) {
  const std::string dir = rgbdflow::test::kitchen50();
  if (dir.empty()) GTEST_SKIP() << "kitchen-50 not found";
  rgbdflow::test::TempDir tmp;
  const std::string bin = RGBDFLOW_CLI;
  const std::string data = std::filesystem::path(dir).parent_path().string();
  ASSERT_EQ(sh("RGBDFLOW_TEST_DATA=" + data + " " + bin + " run -q " + source_dir() +
               "/examples/tum_trajectory.yaml --out " + tmp.path()),
            0);
  ASSERT_TRUE(std::filesystem::exists(tmp.file("kitchen50_gt.txt")));
  EXPECT_EQ(sh(bin + " eval --gt " + dir + "/groundtruth.txt --est " + tmp.file("kitchen50_gt.txt") +
               " --align none --fail-above 1e-6"),
            0);
}

}  // namespace
