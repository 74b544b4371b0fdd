// Harness and plugin loader: a real plugin by type name; ABI and entry-point checks.
#include <gtest/gtest.h>

#include <cstdlib>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/graph/plugin_loader.hpp"

namespace rgbdflow {
namespace {

class HarnessTest : public ::testing::Test {
 protected:
  void SetUp() override { setenv("RGBDFLOW_PLUGIN_PATH", RGBDFLOW_TEST_PLUGIN_DIR, 1); }
};

TEST_F(HarnessTest, RunsRealPluginByTypeName) {
  Harness h("test_scale", {{"factor", 3.0}});
  for (int i = 0; i < 5; ++i) h.push("in", 1.5 * i, Header{static_cast<std::uint64_t>(i), 0, "x"});
  h.run();
  const auto out = h.outputs<double>("out");
  ASSERT_EQ(out.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(*out[i], 4.5 * i);
  EXPECT_EQ(h.packets("out")[3].header().seq, 3u);
  EXPECT_EQ(h.spec().find_param("factor")->max, 10.0);
}

TEST_F(HarnessTest, RejectsBadParametersLikeTheLoader) {
  try {
    Harness h("test_scale", {{"factor", 30.0}});
    FAIL() << "out-of-range parameter accepted";
  } catch (const GraphError& e) {
    EXPECT_NE(std::string(e.what()).find("factor"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[-10, 10]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Harness("test_scale", {{"fcator", 1.0}}), GraphError);
  EXPECT_THROW(Harness("test_scale", {{"factor", std::string("two")}}), GraphError);
}

TEST_F(HarnessTest, RejectsWrongInputTypeAndUnknownPort) {
  Harness h("test_scale");
  EXPECT_THROW(h.push("in", std::int64_t{1}), std::invalid_argument);
  EXPECT_THROW(h.push("nope", 1.0), std::invalid_argument);
}

TEST_F(HarnessTest, UnknownTypeNamesSearchPath) {
  try {
    Harness h("no_such_node");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("rgbdflow_node_no_such_node.so"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(RGBDFLOW_TEST_PLUGIN_DIR), std::string::npos) << e.what();
  }
}

TEST_F(HarnessTest, LoaderRefusesOtherAbiVersionByName) {
  PluginLoader loader;
  Registry r;
  try {
    loader.load_node_type("test_bad_abi", r);
    FAIL() << "plugin of another ABI loaded";
  } catch (const PluginError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("rgbdflow_node_test_bad_abi.so"), std::string::npos) << msg;
    EXPECT_NE(msg.find("ABI version 999"), std::string::npos) << msg;
    EXPECT_NE(msg.find("ABI version " + std::to_string(kAbiVersion)), std::string::npos) << msg;
  }
}

TEST_F(HarnessTest, LoaderRefusesSharedObjectWithoutEntryPoint) {
  PluginLoader loader;
  Registry r;
  EXPECT_THROW(loader.load_node_type("test_no_entry", r), PluginError);
  EXPECT_FALSE(loader.load_node_type("absent", r));
  const auto errors = loader.load_all(r);
  EXPECT_EQ(errors.size(), 2u);  // bad ABI and no entry point; test_scale loads
  EXPECT_NE(r.find("test_scale"), nullptr);
  EXPECT_EQ(closest_match("test_scael", r.names()), "test_scale");
}

}  // namespace
}  // namespace rgbdflow
