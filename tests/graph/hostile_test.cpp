// Hostile input to the loader and the plugin loader: YAML alias bombs, odd names,
// integers past their C++ type, node types' static parameter checks, truncated and
// foreign plugin files, unreadable search path entries. Each case asserts the message
// and its place; none may crash the process.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/graph/loader.hpp"

namespace {

namespace fs = std::filesystem;
using rgbdflow::Diagnostic;
using rgbdflow::GraphError;
using rgbdflow::LoadOptions;
using rgbdflow::NodeConfig;
using rgbdflow::ParamErrors;
using rgbdflow::Params;
using rgbdflow::PluginError;
using rgbdflow::PluginLoader;
using rgbdflow::Registry;

class Source : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Output<std::int64_t> kOut{"out", "values"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Test source with int parameters of both C++ types.").traits(rgbdflow::kSource);
    s.output(kOut);
    s.param("frames", 300, "an int, read as int");
    s.param("count", 10, "an int with a range").range(0, 1000);
    s.param("seed", std::int64_t{7}, "an int, read as std::int64_t");
  }
  explicit Source(const rgbdflow::NodeConfig&) {}
  void process(rgbdflow::Context& ctx) override { ctx.finish(); }
};

// A node type with a static check: `pose` holds 0 or 7 numbers, `topic` is not empty.
class Checked : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<std::int64_t> kIn{"in", "values"};
  static constexpr rgbdflow::Input<std::int64_t> kPrior{"prior", "optional prior", true};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Test sink with a static parameter check.").traits(rgbdflow::kSink);
    s.input(kIn).input(kPrior);
    s.param("pose", std::vector<double>{}, "0 or 7 numbers");
    s.param("topic", "", "must not be empty");
    s.param("limit", 5, "in [0, 10]").range(0, 10);
    s.param("use_prior", false, "needs input 'prior' connected");
    s.check([](const NodeConfig& c, ParamErrors& e) {
      if (c.params.get<bool>("use_prior") && !c.connected(kPrior))
        e.error("use_prior", "needs input 'prior' connected");
    });
    s.check([](const NodeConfig& c, ParamErrors& e) {
      const Params& p = c.params;
      if (const auto n = p.get<std::vector<double>>("pose").size(); n != 0 && n != 7)
        e.error("pose", "expected 0 or 7 numbers, got " + std::to_string(n));
      if (p.get<std::string>("topic").empty()) e.error("topic", "expected a topic name, got ''");
    });
  }
  explicit Checked(const rgbdflow::NodeConfig&) { ++constructed; }
  void process(rgbdflow::Context&) override {}
  static inline int constructed = 0;
};

std::string dump(const std::vector<Diagnostic>& d) {
  std::string all;
  for (const auto& x : d) all += x.str() + "\n";
  return all;
}

class HostileTest : public ::testing::Test {
 protected:
  HostileTest() {
    registry_.add_node<Source>("source");
    registry_.add_node<Checked>("checked");
    dir_ = fs::temp_directory_path() / ("rgbdflow_hostile_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  ~HostileTest() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::all, fs::perm_options::add, ec);
    for (const auto& e : fs::recursive_directory_iterator(dir_, ec))
      fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }

  std::vector<Diagnostic> errors(const std::string& yaml, const LoadOptions& options = {}) {
    try {
      rgbdflow::load_graph_string(yaml, registry_, options, "g.yaml");
    } catch (const GraphError& e) {
      return e.diagnostics();
    }
    ADD_FAILURE() << "expected a GraphError for:\n" << yaml.substr(0, 400);
    return {};
  }
  Diagnostic error(const std::string& yaml, const LoadOptions& options = {}) {
    auto d = errors(yaml, options);
    EXPECT_EQ(d.size(), 1u) << dump(d);
    return d.empty() ? Diagnostic{} : d.front();
  }

  // A copy of a real plugin of the test build, under `name` in this test's directory.
  fs::path copy_plugin(const std::string& from_type, const std::string& name) {
    const fs::path src = fs::path(RGBDFLOW_TEST_PLUGIN_DIR) / ("rgbdflow_node_" + from_type + ".so");
    const fs::path dst = dir_ / name;
    fs::copy_file(src, dst, fs::copy_options::overwrite_existing);
    return dst;
  }

  Registry registry_;
  fs::path dir_;
};

const char* kSourceToChecked = R"(graph: g
nodes:
  src:
    type: source
  sink:
    type: checked
    params: { pose: [], topic: t }
    inputs: { in: src.out }
)";

// ---------------------------------------------------------------------------
// YAML aliases and nesting

// Nine levels of ten aliases each: 10^9 nodes when expanded, a few hundred bytes of text.
std::string billion_laughs() {
  std::string y =
      "graph: g\nnodes:\n  src:\n    type: source\nbomb:\n  l0: &l0 [lol, lol, lol, lol, lol, lol, "
      "lol, lol, lol, lol]\n";
  for (int i = 1; i <= 9; ++i) {
    const std::string prev = "*l" + std::to_string(i - 1);
    y += "  l" + std::to_string(i) + ": &l" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) y += (k ? ", " : "") + prev;
    y += "]\n";
  }
  return y;
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

// Loads the bomb with 1 GiB of address space (not under sanitizers, which reserve more):
// an expansion without limit dies of it instead of eating the machine. Exit 2: refused.
void load_bomb(Registry& registry) {
  if (!kSanitized) {
    const rlimit lim{rlim_t{1} << 30, rlim_t{1} << 30};
    ::setrlimit(RLIMIT_AS, &lim);
  }
  try {
    rgbdflow::load_graph_string(billion_laughs(), registry, {}, "bomb.yaml");
  } catch (const GraphError& e) {
    std::fprintf(stderr, "%s\n", dump(e.diagnostics()).c_str());
    std::fflush(stderr);
    ::_exit(2);
  } catch (...) {
    ::_exit(3);
  }
  ::_exit(0);
}

TEST_F(HostileTest, AliasBombFailsFastNamingTheFile) {
  EXPECT_EXIT(
      load_bomb(registry_), ::testing::ExitedWithCode(2),
      "bomb.yaml:[0-9]+:[0-9]+: error: the graph file expands to more than 100000 YAML nodes \\(aliases "
      "counted at every use\\)");
}

TEST_F(HostileTest, AliasesWithinTheLimitStillWork) {
  // An anchor used a few times is ordinary YAML.
  const auto g = rgbdflow::load_graph_string(R"(graph: g
nodes:
  src:
    type: source
    params: &p { frames: 3 }
  sink:
    type: checked
    params: { pose: &pose [0, 0, 0, 0, 0, 0, 1], topic: t }
    inputs: { in: src.out }
)",
                                             registry_, {}, "g.yaml");
  EXPECT_EQ(g.find_node("src")->params.get<int>("frames"), 3);
  EXPECT_EQ(g.find_node("sink")->params.get<std::vector<double>>("pose").size(), 7u);
}

TEST_F(HostileTest, DeepNestingIsRefusedAtItsLine) {
  std::string y = "graph: g\nnodes:\n  src:\n    type: source\nx:\n";
  std::string open, close;
  for (int i = 0; i < 100; ++i) {
    open += "[";
    close += "]";
  }
  y += "  deep: " + open + close + "\n";
  const Diagnostic d = error(y);
  EXPECT_EQ(d.loc.line, 6) << d.str();
  EXPECT_EQ(d.message, "the graph file nests deeper than 64 levels (aliases counted at every use)");
}

// ---------------------------------------------------------------------------
// Names

TEST_F(HostileTest, LongGraphNameIsRefused) {
  const std::string name(300, 'g');
  const Diagnostic d = error("graph: " + name + "\nnodes:\n  src:\n    type: source\n");
  EXPECT_EQ(d.loc.line, 1);
  EXPECT_EQ(d.loc.col, 8);
  EXPECT_EQ(d.message, "bad graph name '" + std::string(40, 'g') + "...': longer than 64 characters (300)");
}

TEST_F(HostileTest, GraphNameWithControlCharactersIsRefused) {
  const Diagnostic d = error("graph: \"a\\nb\\x01\"\nnodes:\n  src:\n    type: source\n");
  EXPECT_EQ(d.loc.line, 1);
  EXPECT_EQ(d.loc.col, 8);
  EXPECT_EQ(
      d.message,
      "bad graph name 'a\\nb\\x01': expected letters, digits, '_' or '-', starting with a letter or '_' "
      "(at most 64 characters)");
  EXPECT_EQ(error("graph: 'my graph'\nnodes:\n  src:\n    type: source\n").loc.col, 8);
}

TEST_F(HostileTest, LongNodeNameIsRefused) {
  const std::string name(65, 'n');
  const Diagnostic d = error("graph: g\nnodes:\n  " + name + ":\n    type: source\n");
  EXPECT_EQ(d.loc.line, 3);
  EXPECT_EQ(d.loc.col, 3);
  EXPECT_EQ(d.message, "bad node name '" + std::string(40, 'n') + "...': longer than 64 characters (65)");
  // 64 characters are fine.
  EXPECT_NO_THROW(rgbdflow::load_graph_string(
      "graph: g\nnodes:\n  " + std::string(64, 'n') + ":\n    type: source\n", registry_, {}, "g.yaml"));
}

// ---------------------------------------------------------------------------
// Integers and their C++ type

TEST_F(HostileTest, IntParameterPastInt32IsRefusedNotWrapped) {
  for (const char* v : {"4294967297", "2147483648", "-2147483649"}) {
    LoadOptions o;
    o.overrides = {std::string("src.frames=") + v};
    const Diagnostic d = error(kSourceToChecked, o);
    EXPECT_EQ(d.loc.file, std::string("--set src.frames=") + v);
    EXPECT_EQ(d.message, std::string("node 'src' parameter 'frames' is ") + v +
                             ", expected a value of type int in [-2147483648, 2147483647] (it is read as "
                             "a 32-bit int) (from --set)");
  }
  // In the file: at the value.
  const Diagnostic d =
      error("graph: g\nnodes:\n  src:\n    type: source\n    params: { frames: 4294967297 }\n");
  EXPECT_EQ(d.loc.line, 5);
  EXPECT_EQ(d.loc.col, 23);
  // The limits of the type still hold at the edges.
  LoadOptions o;
  o.overrides = {"src.frames=2147483647"};
  const auto g = rgbdflow::load_graph_string(kSourceToChecked, registry_, o, "g.yaml");
  EXPECT_EQ(g.find_node("src")->params.get<int>("frames"), 2147483647);
}

TEST_F(HostileTest, Int64ParameterTakesLargeValues) {
  LoadOptions o;
  o.overrides = {"src.seed=4294967297"};
  const auto g = rgbdflow::load_graph_string(kSourceToChecked, registry_, o, "g.yaml");
  EXPECT_EQ(g.find_node("src")->params.get<std::int64_t>("seed"), 4294967297);
  // Read as a narrower type, it is refused instead of wrapped.
  EXPECT_THROW((void)g.find_node("src")->params.get<int>("seed"), std::out_of_range);
  EXPECT_THROW((void)g.find_node("src")->params.get<std::uint16_t>("seed"), std::out_of_range);
}

TEST_F(HostileTest, DeclaredRangeIsShownWhenItIsNarrower) {
  LoadOptions o;
  o.overrides = {"src.count=4294967297"};
  EXPECT_EQ(
      error(kSourceToChecked, o).message,
      "node 'src' parameter 'count' is 4294967297, expected a value of type int in [0, 1000] (from --set)");
}

// ---------------------------------------------------------------------------
// Static checks of a node type

TEST_F(HostileTest, StaticCheckReportsAtTheValue) {
  const auto d = errors(R"(graph: g
nodes:
  src:
    type: source
  sink:
    type: checked
    params:
      pose: [1, 2]
      topic: ''
    inputs: { in: src.out }
)");
  ASSERT_EQ(d.size(), 2u) << dump(d);
  EXPECT_EQ(d[0].str(), "g.yaml:8:13: error: node 'sink' parameter 'pose': expected 0 or 7 numbers, got 2");
  EXPECT_EQ(d[1].str(), "g.yaml:9:14: error: node 'sink' parameter 'topic': expected a topic name, got ''");
}

TEST_F(HostileTest, StaticCheckOfAnOverrideNamesTheOverride) {
  LoadOptions o;
  o.overrides = {"sink.pose=[1,2]"};
  const Diagnostic d = error(kSourceToChecked, o);
  EXPECT_EQ(
      d.str(),
      "--set sink.pose=[1,2]: error: node 'sink' parameter 'pose': expected 0 or 7 numbers, got 2 (from "
      "--set)");
}

TEST_F(HostileTest, StaticCheckOfADefaultPointsAtTheNode) {
  const Diagnostic d = error(
      "graph: g\nnodes:\n  src:\n    type: source\n  sink:\n    type: checked\n"
      "    inputs: { in: src.out }\n");
  EXPECT_EQ(d.str(),
            "g.yaml:5:3: error: node 'sink' parameter 'topic' (its default): expected a topic name, got ''");
}

TEST_F(HostileTest, StaticCheckSeesTheConnectedInputs) {
  const std::string yaml = R"(graph: g
nodes:
  src:
    type: source
  sink:
    type: checked
    params: { topic: t, use_prior: true }
    inputs: { in: src.out }
)";
  EXPECT_EQ(error(yaml).str(),
            "g.yaml:7:36: error: node 'sink' parameter 'use_prior': needs input 'prior' connected");
  const std::string connected = yaml.substr(0, yaml.size() - 3) + ", prior: src.out }\n";
  EXPECT_NO_THROW(rgbdflow::load_graph_string(connected, registry_, {}, "g.yaml")) << connected;
}

TEST_F(HostileTest, StaticCheckWaitsForValidValues) {
  // A value the declared range already refuses: one error, not a second from the check.
  const auto d = errors(R"(graph: g
nodes:
  src:
    type: source
  sink:
    type: checked
    params: { limit: 11 }
    inputs: { in: src.out }
)");
  ASSERT_EQ(d.size(), 1u) << dump(d);
  EXPECT_NE(d[0].message.find("parameter 'limit' is 11"), std::string::npos) << d[0].message;
}

TEST_F(HostileTest, StaticCheckRunsBeforeEveryConstruction) {
  const rgbdflow::NodeType* t = registry_.find("checked");
  ASSERT_NE(t, nullptr);
  rgbdflow::NodeConfig c;
  c.name = "sink";
  c.type = "checked";
  c.params = Params({{"pose", std::vector<double>{1, 2}},
                     {"topic", std::string()},
                     {"limit", std::int64_t{1}},
                     {"use_prior", false}});
  Checked::constructed = 0;
  try {
    (void)t->create(c);
    ADD_FAILURE() << "expected the check to refuse the parameters";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(
        e.what(),
        "parameter 'pose': expected 0 or 7 numbers, got 2; parameter 'topic': expected a topic name, "
        "got ''");
  }
  EXPECT_EQ(Checked::constructed, 0);
  c.params = Params({{"pose", std::vector<double>{}},
                     {"topic", std::string("t")},
                     {"limit", std::int64_t{1}},
                     {"use_prior", false}});
  EXPECT_TRUE(t->create(c) != nullptr);
  EXPECT_EQ(Checked::constructed, 1);
}

// Real node types whose constructor checks moved into a static check: built through the
// harness (the registry's factory), the check refuses before the constructor runs.
bool have_build_plugin(const std::string& type) {
  return fs::exists(fs::path(RGBDFLOW_BUILD_PLUGIN_DIR) / ("rgbdflow_node_" + type + ".so"));
}

std::string construction_error(const std::string& type,
                               const std::map<std::string, rgbdflow::ParamValue>& p) {
  try {
    rgbdflow::Harness h(type, p);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(constructed)";
}

TEST_F(HostileTest, RealNodeTypesCheckTheirParametersStatically) {
  if (have_build_plugin("besl")) {
    EXPECT_EQ(construction_error("besl", {{"thresholds_m", std::vector<double>{}}}),
              "parameter 'thresholds_m': expected at least one threshold, each > 0 m, got []");
    EXPECT_EQ(construction_error("besl", {{"thresholds_m", std::vector<double>{0.1, 0}}}),
              "parameter 'thresholds_m': expected at least one threshold, each > 0 m, got [0.1, 0]");
    EXPECT_EQ(construction_error("besl", {{"thresholds_m", std::vector<double>{0.1}}}), "(constructed)");
  }
  if (have_build_plugin("image_writer")) {
    EXPECT_EQ(construction_error("image_writer", {{"pattern", std::string("img.png")}}),
              "parameter 'pattern': 'img.png' needs exactly one %d conversion (e.g. img_%06d.png)");
    EXPECT_EQ(construction_error("image_writer", {{"pattern", std::string("img_%d.png")}}), "(constructed)");
  }
  if (have_build_plugin("vdb_fusion")) {
    EXPECT_EQ(construction_error("vdb_fusion", {{"preview_pose", std::vector<double>{1, 2}}}),
              "parameter 'preview_pose': expected 0 or 7 numbers (tx ty tz qx qy qz qw), got 2");
  }
}

// ---------------------------------------------------------------------------
// Plugin files

// Loads `path` in a child process: exit 2 with the PluginError on stderr, 0 if loaded.
// A SIGBUS (the mapped file is shorter than its headers say) kills only the child.
void load_in_child(const std::string& path) {
  Registry r;
  PluginLoader loader(std::vector<std::string>{});
  try {
    loader.load_file(path, r);
  } catch (const PluginError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    std::fflush(stderr);
    ::_exit(2);
  }
  ::_exit(0);
}

void truncate_to(const fs::path& p, std::uintmax_t size) { fs::resize_file(p, size); }

TEST_F(HostileTest, TruncatedPluginIsRefusedWithItsPath) {
  const fs::path good = copy_plugin("test_scale", "rgbdflow_node_test_scale.so");
  EXPECT_EXIT(load_in_child(good.string()), ::testing::ExitedWithCode(0), "");
  const std::uintmax_t size = fs::file_size(good);
  for (const std::uintmax_t keep : {std::uintmax_t{8192}, size / 2, size - 1, std::uintmax_t{64}}) {
    const fs::path cut = copy_plugin("test_scale", "rgbdflow_node_cut.so");
    truncate_to(cut, keep);
    EXPECT_EXIT(load_in_child(cut.string()), ::testing::ExitedWithCode(2),
                "refusing plugin " + cut.string() + ": truncated.*\\(the file has " + std::to_string(keep) +
                    " bytes\\)")
        << "kept " << keep << " of " << size << " bytes";
  }
}

TEST_F(HostileTest, ForeignFilesAreRefusedWithTheReason) {
  const fs::path p = copy_plugin("test_scale", "rgbdflow_node_x.so");
  auto patch = [&](std::streamoff at, char value) {
    std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(at);
    f.put(value);
  };
  patch(18, 0x28);  // e_machine = EM_ARM (40)
  EXPECT_EXIT(load_in_child(p.string()), ::testing::ExitedWithCode(2),
              "refusing plugin .*: built for another machine \\(ELF machine 40\\)");
  copy_plugin("test_scale", "rgbdflow_node_x.so");
  patch(4, 1);  // ELFCLASS32
  EXPECT_EXIT(load_in_child(p.string()), ::testing::ExitedWithCode(2), "built for 32-bit");
  std::ofstream(p, std::ios::trunc) << "";
  EXPECT_EXIT(load_in_child(p.string()), ::testing::ExitedWithCode(2),
              "refusing plugin .*: not an ELF shared object \\(the file has 0 bytes\\)");
  const fs::path no_entry = fs::path(RGBDFLOW_TEST_PLUGIN_DIR) / "rgbdflow_node_test_no_entry.so";
  EXPECT_EXIT(load_in_child(no_entry.string()), ::testing::ExitedWithCode(2),
              "has no rgbdflow entry point \\(rgbdflow_plugin_abi_version / rgbdflow_plugin_register\\)");
}

TEST_F(HostileTest, PluginThatRegistersAnotherTypeSaysSo) {
  copy_plugin("test_scale", "rgbdflow_node_gt_pose.so");
  Registry r;
  PluginLoader loader({dir_.string()});
  try {
    loader.load_node_type("gt_pose", r);
    ADD_FAILURE() << "expected a PluginError";
  } catch (const PluginError& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "plugin " + (dir_ / "rgbdflow_node_gt_pose.so").string() +
            " loaded but does not provide node type 'gt_pose': it registered node types 'test_scale' (a "
            "node plugin registers the type its file name says: RGBDFLOW_NODE(Class, \"gt_pose\"))");
  }
  // Through the graph loader: the same, at the type, and no "did you mean 'gt_pose'".
  LoadOptions o;
  PluginLoader loader2({dir_.string()});
  o.loader = &loader2;
  const Diagnostic d = error("graph: g\nnodes:\n  a:\n    type: gt_pose\n", o);
  EXPECT_EQ(d.loc.line, 4);
  EXPECT_NE(d.message.find("does not provide node type 'gt_pose'"), std::string::npos) << d.message;
  EXPECT_EQ(d.message.find("did you mean"), std::string::npos) << d.message;
}

TEST_F(HostileTest, SearchPathEntryThatIsNotADirectoryIsWarnedAbout) {
  const fs::path file = dir_ / "a_file";
  std::ofstream(file) << "x";
  PluginLoader loader({file.string(), (dir_ / "missing").string(), dir_.string()});
  std::vector<std::string> warnings;
  loader.set_warning_handler([&](const std::string& w) { warnings.push_back(w); });
  (void)loader.available_node_types();
  Registry r;
  EXPECT_FALSE(loader.load_node_type("nothing_here", r));
  ASSERT_EQ(warnings.size(), 1u);  // once, and not for the missing entry
  EXPECT_EQ(warnings[0], "plugin search path entry " + file.string() + " is skipped: not a directory");
}

// In a child (as user 65534 when run as root): warns about `dir`, does not find the plugin in it.
void search_locked_dir(const std::string& dir) {
  if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(5);
  PluginLoader loader({dir});
  loader.set_warning_handler([](const std::string& w) { std::fprintf(stderr, "%s\n", w.c_str()); });
  Registry r;
  const bool found = loader.load_node_type("test_scale", r);
  std::fflush(stderr);
  ::_exit(found ? 1 : 0);
}

TEST_F(HostileTest, UnreadableSearchPathDirectoryIsWarnedAbout) {
  const fs::path locked = dir_ / "locked";
  fs::create_directories(locked);
  copy_plugin("test_scale", "locked/rgbdflow_node_test_scale.so");
  fs::permissions(locked, fs::perms::none);
  fs::permissions(dir_, fs::perms::owner_all | fs::perms::others_exec | fs::perms::group_exec);
  // Permissions do not bind root: the check runs as user 65534 in a child then.
  EXPECT_EXIT(search_locked_dir(locked.string()), ::testing::ExitedWithCode(0),
              "plugin search path entry " + locked.string() + " is skipped: Permission denied");
}

}  // namespace
