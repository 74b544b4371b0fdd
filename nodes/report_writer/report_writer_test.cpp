// report_writer through its real plugin (rgbdflow::Harness).
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"

namespace {

using rgbdflow::Harness;
using rgbdflow::test::TempDir;

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(ReportWriterNode, LastReportOfEachNameWins) {
  TempDir tmp;
  Harness h("report_writer", {{"dir", std::string("reports")}}, tmp.path());
  h.push("report", rgbdflow::Report{"reg", "{\"n\": 1}", "# one"}, rgbdflow::Header{0, 0, ""});
  h.push("report", rgbdflow::Report{"reg", "{\"n\": 2}", "# two"}, rgbdflow::Header{1, 0, ""});
  h.push("report", rgbdflow::Report{"other", "{}", "x"}, rgbdflow::Header{2, 0, ""});
  h.run();
  EXPECT_EQ(read_all(tmp.file("reports/reg.json")), "{\"n\": 2}\n");
  EXPECT_EQ(read_all(tmp.file("reports/reg.md")), "# two\n");
  EXPECT_TRUE(std::filesystem::exists(tmp.file("reports/other.md")));
}

}  // namespace
