// YAML loader tests: every loader error as a case asserting its message and place,
// and valid graphs round-tripping into GraphDef. Node types are registered directly
// in a Registry, so no plugin is needed.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "rgbdflow/graph/loader.hpp"

namespace {

struct Frame {};
struct Keypoints {};

}  // namespace

RGBDFLOW_PAYLOAD(Frame, "RgbdFrame");
RGBDFLOW_PAYLOAD(Keypoints, "Keypoints");

namespace {

using rgbdflow::Diagnostic;
using rgbdflow::GraphDef;
using rgbdflow::GraphError;
using rgbdflow::LoadOptions;
using rgbdflow::Registry;

class Camera : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Output<Frame> kFrame{"frame", "RGB-D frames"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Test camera.").traits(rgbdflow::kSource);
    s.output(kFrame);
    s.param("scene", "corridor", "scene name").choices({"corridor", "room"});
    s.param("depth_max_m", 3.0, "max depth").range(0.1, 10.0).unit("m");
    s.param("seed", 7, "random seed").min(0);
  }
  explicit Camera(const rgbdflow::NodeConfig&) {}
  void process(rgbdflow::Context& ctx) override { ctx.finish(); }
};

class Feat : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<Frame> kFrame{"frame", "input frame"};
  static constexpr rgbdflow::Output<Keypoints> kKeypoints{"keypoints", "detected keypoints"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Test feature detector.").traits(rgbdflow::kStateless);
    s.input(kFrame).output(kKeypoints);
    s.param("n_features", 500, "max keypoints").range(1, 10000);
    s.param("upright", false, "skip orientation");
    s.param("sigmas", std::vector<double>{1.0, 2.0}, "blur levels");
  }
  explicit Feat(const rgbdflow::NodeConfig&) {}
  void process(rgbdflow::Context&) override {}
};

class Matcher : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<Keypoints> kKeypoints{"keypoints", "keypoints of a frame"};
  static constexpr rgbdflow::Input<double> kPose{"pose", "prior", true};
  static constexpr rgbdflow::Output<std::int64_t> kMatches{"matches", "match count"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Test matcher (stateful).");
    s.input(kKeypoints).input(kPose).output(kMatches);
    s.param("ratio", 0.8, "Lowe ratio").range(0.0, 1.0);
  }
  explicit Matcher(const rgbdflow::NodeConfig&) {}
  void process(rgbdflow::Context&) override {}
};

class Pass : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<std::int64_t> kIn{"in", "value"};
  static constexpr rgbdflow::Output<std::int64_t> kOut{"out", "same value"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Passes ints through.").traits(rgbdflow::kStateless);
    s.input(kIn).output(kOut);
  }
  explicit Pass(const rgbdflow::NodeConfig&) {}
  void process(rgbdflow::Context&) override {}
};

class Writer : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<std::int64_t> kIn{"in", "values to write"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Writes ints.").traits(rgbdflow::kSink);
    s.input(kIn);
    s.required_param("path", rgbdflow::ParamType::kString, "output file");
  }
  explicit Writer(const rgbdflow::NodeConfig&) {}
  void process(rgbdflow::Context&) override {}
};

std::string dump(const std::vector<Diagnostic>& d) {
  std::string all;
  for (const auto& x : d) all += x.str() + "\n";
  return all;
}

// An extension that owns the node key `record:` (a mapping from output port to a file
// name, or { file: f, every: N }); the loader knows nothing else of it.
class Recorder : public rgbdflow::Extension {
 public:
  static std::vector<rgbdflow::NodeKey> node_keys() {
    return {{"record", R"({"description": "a mapping from output port to a file or { file: f, every: N }",
      "type": "object", "additionalProperties": { "oneOf": [ { "type": "string" },
      { "type": "object", "required": ["file"], "additionalProperties": false,
        "properties": { "file": { "type": "string" }, "every": { "type": "integer", "minimum": 1 } } } ] } })"}};
  }
  void configure(const rgbdflow::ExtensionContext&) override {}
};

class LoaderTest : public ::testing::Test {
 protected:
  LoaderTest() {
    registry_.add_node<Camera>("cam");
    registry_.add_node<Feat>("feat");
    registry_.add_node<Matcher>("matcher");
    registry_.add_node<Pass>("pass");
    registry_.add_node<Writer>("writer");
    registry_.add_extension<Recorder>("recorder");
  }

  GraphDef load(const std::string& yaml, const LoadOptions& options = {}) {
    return rgbdflow::load_graph_string(yaml, registry_, options, "g.yaml");
  }

  std::vector<Diagnostic> errors(const std::string& yaml, const LoadOptions& options = {}) {
    try {
      load(yaml, options);
    } catch (const GraphError& e) {
      return e.diagnostics();
    }
    ADD_FAILURE() << "expected a GraphError for:\n" << yaml;
    return {};
  }

  // The one diagnostic of `yaml`; fails unless there is exactly one.
  Diagnostic error(const std::string& yaml, const LoadOptions& options = {}) {
    auto d = errors(yaml, options);
    if (d.size() != 1) {
      std::string all;
      for (const auto& x : d) all += x.str() + "\n";
      ADD_FAILURE() << "expected exactly one diagnostic, got " << d.size() << ":\n" << all;
      return d.empty() ? Diagnostic{} : d.front();
    }
    return d.front();
  }

  Registry registry_;
};

// A valid chain camera -> sift -> match -> count -> out, used by several cases.
const char* kChain = R"(graph: chain
nodes:
  camera:
    type: cam
  sift:
    type: feat
    inputs: { frame: camera.frame }
  match:
    type: matcher
    inputs: { keypoints: sift.keypoints }
  out:
    type: writer
    params: { path: out.txt }
    inputs: { in: match.matches }
)";

// ---------------------------------------------------------------------------
// Valid graphs

TEST_F(LoaderTest, ValidChainFillsDefaults) {
  const GraphDef g = load(kChain);
  EXPECT_EQ(g.name, "chain");
  EXPECT_EQ(g.file, "");
  ASSERT_EQ(g.nodes.size(), 4u);
  EXPECT_EQ(g.nodes[0].name, "camera");
  EXPECT_EQ(g.nodes[0].type, "cam");
  EXPECT_EQ(g.nodes[0].loc.line, 3);
  EXPECT_EQ(g.nodes[0].loc.col, 3);
  EXPECT_EQ(g.nodes[0].params.get<std::string>("scene"), "corridor");
  EXPECT_DOUBLE_EQ(g.nodes[0].params.get<double>("depth_max_m"), 3.0);
  EXPECT_EQ(g.nodes[0].params.get<int>("seed"), 7);
  EXPECT_EQ(g.nodes[1].params.get<int>("n_features"), 500);
  EXPECT_EQ(g.nodes[1].params.get<std::vector<double>>("sigmas"), (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(g.nodes[3].params.get<std::string>("path"), "out.txt");
  ASSERT_EQ(g.edges.size(), 3u);
  EXPECT_EQ(g.edges[0].from_node, "camera");
  EXPECT_EQ(g.edges[0].from_port, "frame");
  EXPECT_EQ(g.edges[0].to_node, "sift");
  EXPECT_EQ(g.edges[0].to_port, "frame");
  EXPECT_EQ(g.edges[0].queue, 4u);
  EXPECT_EQ(g.edges[0].policy, rgbdflow::QueuePolicy::kBlock);
  EXPECT_EQ(g.edges[0].loc.line, 7);
  EXPECT_EQ(g.edges[0].loc.col, 22);
  EXPECT_TRUE(g.extensions.empty());
  ASSERT_NE(g.find_node("match"), nullptr);
  EXPECT_EQ(g.find_node("nothing"), nullptr);
}

TEST_F(LoaderTest, ValidFullGraphRoundTrips) {
  const GraphDef g = load(R"(graph: full
defaults: { queue: 6, policy: drop_oldest }
nodes:
  camera:
    type: cam
    params: { scene: room, depth_max_m: 5, seed: 3 }
  sift:
    type: feat
    parallel: 2
    params:
      n_features: 800
      upright: true
      sigmas: [0.5, 1, 1.5]
    inputs:
      frame: { from: camera.frame, queue: 8, policy: latest }
    record:
      keypoints: sift.txt
  match:
    type: matcher
    align: { by: stamp, tolerance_ms: 10 }
    inputs:
      keypoints: { from: sift.keypoints, policy: block }
    record:
      matches: { file: matches.txt, every: 5 }
  out:
    type: writer
    align: any
    params: { path: "42" }
    inputs: { in: match.matches }
extensions:
  recorder: { domain: 3, profile: p.xml }
)");
  ASSERT_EQ(g.nodes.size(), 4u);
  const auto& cam = g.nodes[0];
  EXPECT_EQ(cam.params.get<std::string>("scene"), "room");
  // An int literal is accepted for a double parameter and stored as a double.
  EXPECT_TRUE(std::holds_alternative<double>(cam.params.values().at("depth_max_m")));
  EXPECT_DOUBLE_EQ(cam.params.get<double>("depth_max_m"), 5.0);
  EXPECT_EQ(cam.params.get<int>("seed"), 3);
  const auto& sift = g.nodes[1];
  EXPECT_EQ(sift.parallel, 2);
  EXPECT_EQ(sift.params.get<int>("n_features"), 800);
  EXPECT_TRUE(sift.params.get<bool>("upright"));
  EXPECT_EQ(sift.params.get<std::vector<double>>("sigmas"), (std::vector<double>{0.5, 1.0, 1.5}));
  EXPECT_EQ(sift.align, rgbdflow::AlignBy::kSeq);
  const auto& match = g.nodes[2];
  EXPECT_EQ(match.align, rgbdflow::AlignBy::kStamp);
  EXPECT_DOUBLE_EQ(match.align_tolerance_s, 0.010);
  EXPECT_EQ(g.nodes[3].align, rgbdflow::AlignBy::kAny);
  EXPECT_EQ(g.nodes[3].params.get<std::string>("path"), "42");  // quoted: a string

  ASSERT_EQ(g.edges.size(), 3u);
  EXPECT_EQ(g.edges[0].queue, 8u);
  EXPECT_EQ(g.edges[0].policy, rgbdflow::QueuePolicy::kLatest);
  EXPECT_EQ(g.edges[1].queue, 6u);  // from defaults
  EXPECT_EQ(g.edges[1].policy, rgbdflow::QueuePolicy::kBlock);
  EXPECT_EQ(g.edges[2].queue, 6u);
  EXPECT_EQ(g.edges[2].policy, rgbdflow::QueuePolicy::kDropOldest);

  ASSERT_EQ(g.extensions.count("recorder"), 1u);
  const auto& rec = g.extensions.at("recorder");
  EXPECT_EQ(rec.options.at("domain"), "3");
  EXPECT_EQ(rec.options.at("profile"), "p.xml");
  EXPECT_EQ(rec.graph_name, "full");
  EXPECT_EQ(rec.loc.line, 31);
  // The owned keys, node by node, with their places; the extension checks their meaning.
  ASSERT_EQ(rec.sections.size(), 2u);
  EXPECT_EQ(rec.sections[0].node, "sift");
  EXPECT_EQ(rec.sections[0].type, "feat");
  EXPECT_EQ(rec.sections[0].key, "record");
  ASSERT_NE(rec.sections[0].spec, nullptr);
  EXPECT_NE(rec.sections[0].spec->find_output("keypoints"), nullptr);
  ASSERT_EQ(rec.sections[0].value.items.size(), 1u);
  EXPECT_EQ(rec.sections[0].value.items[0].first, "keypoints");
  EXPECT_EQ(rec.sections[0].value.items[0].second.text, "sift.txt");
  EXPECT_EQ(rec.sections[0].value.items[0].second.key_loc.line, 17);
  EXPECT_EQ(rec.sections[0].value.items[0].second.loc.col, 18);
  const rgbdflow::ConfigValue& matches = rec.sections[1].value.items.at(0).second;
  ASSERT_NE(matches.find("every"), nullptr);
  EXPECT_EQ(matches.find("every")->text, "5");
  EXPECT_EQ(matches.find("file")->text, "matches.txt");
  EXPECT_EQ(matches.find("every")->loc.line, 24);
}

TEST_F(LoaderTest, OwnedKeyImpliesItsExtension) {
  const GraphDef g = load(R"(graph: p
nodes:
  camera:
    type: cam
    record: { frame: frames.txt }
)");
  ASSERT_EQ(g.extensions.count("recorder"), 1u);
  EXPECT_EQ(g.extensions.at("recorder").loc.line, 5);
  EXPECT_EQ(g.extensions.at("recorder").sections.at(0).node, "camera");
}

TEST_F(LoaderTest, OwnedKeyIsCheckedAgainstTheExtensionsSchema) {
  const Diagnostic d = error(R"(graph: p
nodes:
  camera:
    type: cam
    record: { frame: { file: f.txt, every: 0 } }
)");
  EXPECT_EQ(d.loc.line, 5);
  EXPECT_EQ(d.loc.col, 44);
  EXPECT_EQ(d.message.rfind("'nodes.camera.record.frame.every': expected ", 0), 0u) << d.message;
  EXPECT_NE(d.message.find("got an int 0"), std::string::npos) << d.message;
}

TEST_F(LoaderTest, OverridesReplaceParams) {
  LoadOptions o;
  o.overrides = {"camera.seed=11", "camera.scene=room", "sift.sigmas=[3, 4]", "camera.depth_max_m=2"};
  const GraphDef g = load(kChain, o);
  EXPECT_EQ(g.nodes[0].params.get<int>("seed"), 11);
  EXPECT_EQ(g.nodes[0].params.get<std::string>("scene"), "room");
  EXPECT_DOUBLE_EQ(g.nodes[0].params.get<double>("depth_max_m"), 2.0);
  EXPECT_EQ(g.nodes[1].params.get<std::vector<double>>("sigmas"), (std::vector<double>{3.0, 4.0}));
}

TEST_F(LoaderTest, OverrideReplacesABadFileValue) {
  LoadOptions o;
  o.overrides = {"camera.seed=1"};
  const GraphDef g = load(R"(graph: g
nodes:
  camera:
    type: cam
    params: { seed: -5 }
)",
                          o);
  EXPECT_EQ(g.nodes[0].params.get<int>("seed"), 1);
}

TEST_F(LoaderTest, LoadsFromFileAndNamesItInErrors) {
  const auto dir = std::filesystem::temp_directory_path() / ("rgbdflow_loader_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "g.yaml").string();
  { std::ofstream(path) << kChain; }
  const GraphDef g = rgbdflow::load_graph_file(path, registry_);
  EXPECT_EQ(g.file, path);
  { std::ofstream(path) << "graph: g\nnodes:\n  camera:\n    type: camm\n"; }
  try {
    rgbdflow::load_graph_file(path, registry_);
    ADD_FAILURE() << "expected a GraphError";
  } catch (const GraphError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics()[0].str().rfind(path + ":4:11: error: ", 0), 0u) << e.diagnostics()[0].str();
  }
  try {
    rgbdflow::load_graph_file((dir / "missing.yaml").string(), registry_);
    ADD_FAILURE() << "expected a GraphError";
  } catch (const GraphError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------
// One case per error

TEST_F(LoaderTest, UnknownNodeTypeSuggestsClosest) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
  sift:
    type: fet
)");
  EXPECT_EQ(d.loc.file, "g.yaml");
  EXPECT_EQ(d.loc.line, 6);
  EXPECT_EQ(d.loc.col, 11);
  EXPECT_EQ(d.message, "node 'sift': unknown node type 'fet' (did you mean 'feat'?)");
  EXPECT_EQ(d.str(), "g.yaml:6:11: error: node 'sift': unknown node type 'fet' (did you mean 'feat'?)");
}

TEST_F(LoaderTest, PluginNotFoundNamesTheSearchPath) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("rgbdflow_noplugins_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  rgbdflow::PluginLoader loader({dir.string()});
  LoadOptions o;
  o.loader = &loader;
  const auto d = errors("graph: g\nnodes:\n  a:\n    type: no_such_type\n  b:\n    type: other_type\n", o);
  ASSERT_EQ(d.size(), 2u) << dump(d);
  EXPECT_EQ(d[0].loc.line, 4);
  EXPECT_EQ(d[0].message,
            "node 'a': unknown node type 'no_such_type'; plugin rgbdflow_node_no_such_type.so not "
            "found on the search path: " +
                dir.string());
  EXPECT_EQ(d[1].loc.line, 6);
  EXPECT_EQ(d[1].message,
            "node 'b': unknown node type 'other_type'; plugin rgbdflow_node_other_type.so not "
            "found on the search path (listed above)");
  std::filesystem::remove_all(dir);
}

TEST_F(LoaderTest, BrokenPluginIsReportedAtTheType) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("rgbdflow_badplugin_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  { std::ofstream(dir / "rgbdflow_node_broken.so") << "not an ELF file"; }
  rgbdflow::PluginLoader loader({dir.string()});
  LoadOptions o;
  o.loader = &loader;
  const Diagnostic d = error("graph: g\nnodes:\n  a:\n    type: broken\n", o);
  EXPECT_EQ(d.loc.line, 4);
  EXPECT_EQ(d.loc.col, 11);
  EXPECT_EQ(d.message.rfind("node 'a': cannot load node type 'broken': ", 0), 0u) << d.message;
  EXPECT_NE(d.message.find("rgbdflow_node_broken.so"), std::string::npos) << d.message;
  std::filesystem::remove_all(dir);
}

TEST_F(LoaderTest, UnknownInputPortListsValidOnes) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
  sift:
    type: feat
    inputs:
      frames: camera.frame
)");
  EXPECT_EQ(d.loc.line, 8);
  EXPECT_EQ(d.loc.col, 7);
  EXPECT_EQ(
      d.message,
      "node 'sift' (type feat) has no input 'frames' (did you mean 'frame'?); inputs: frame (RgbdFrame)");
}

// Found by the loader fuzzer: malformed UTF-8 made the schema validator read past the
// end of the string (ASan); such text is refused and never reaches the validator.
TEST_F(LoaderTest, MalformedUtf8IsRefusedWithoutReachingTheSchemaValidator) {
  EXPECT_THROW(load("graph: \"g\xa3\xa3\xa3\xa3\"\nnodes:\n  camera:\n    type: cam\n"), GraphError);
  EXPECT_THROW(load("graph: g\nnodes:\n  camera:\n    type: cam\n    params: { x: \"\xa3\xa3\" }\n"),
               GraphError);
  EXPECT_NO_THROW(load("graph: g\nnodes:\n  camera:\n    type: cam\n# caf\xc3\xa9\n"));
}

TEST_F(LoaderTest, InputOnASourceNode) {
  const Diagnostic d = error("graph: g\nnodes:\n  camera:\n    type: cam\n    inputs: { x: camera.frame }\n");
  EXPECT_EQ(d.loc.line, 5);
  EXPECT_EQ(d.loc.col, 15);
  EXPECT_EQ(d.message, "node 'camera' (type cam) has no input 'x'; it has no inputs");
}

TEST_F(LoaderTest, UnknownOutputPortPointsAtThePort) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
  sift:
    type: feat
    inputs:
      frame: camera.frane
)");
  EXPECT_EQ(d.loc.line, 8);
  EXPECT_EQ(d.loc.col, 21);  // the 'frane' part of 'camera.frane'
  EXPECT_EQ(
      d.message,
      "node 'sift' input 'frame': node 'camera' (type cam) has no output 'frane' (did you mean 'frame'?); "
      "outputs: frame (RgbdFrame)");
}

TEST_F(LoaderTest, ReferenceToUnknownNode) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
  sift:
    type: feat
    inputs:
      frame: { from: camrea.frame, queue: 2 }
)");
  EXPECT_EQ(d.loc.line, 8);
  EXPECT_EQ(d.loc.col, 22);
  EXPECT_EQ(d.message, "node 'sift' input 'frame': no node named 'camrea' (did you mean 'camera'?)");
}

TEST_F(LoaderTest, UnknownParamSuggestsClosest) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
    params:
      sed: 3
)");
  EXPECT_EQ(d.loc.line, 6);
  EXPECT_EQ(d.loc.col, 7);
  EXPECT_EQ(d.message,
            "node 'camera' (type cam) has no parameter 'sed' (did you mean 'seed'?); parameters: scene, "
            "depth_max_m, seed");
}

TEST_F(LoaderTest, MistypedParams) {
  const auto d = errors(R"(graph: g
nodes:
  camera:
    type: cam
    params: { scene: 5, seed: 2.5, depth_max_m: deep }
  sift:
    type: feat
    params: { upright: 1, sigmas: [1, x] }
    inputs: { frame: camera.frame }
)");
  ASSERT_EQ(d.size(), 5u) << dump(d);
  EXPECT_EQ(d[0].loc.line, 5);
  EXPECT_EQ(d[0].loc.col, 22);
  EXPECT_EQ(d[0].message,
            "node 'camera' parameter 'scene': expected one of 'corridor', 'room', got an int 5");
  EXPECT_EQ(d[1].loc.col, 31);
  EXPECT_EQ(d[1].message,
            "node 'camera' parameter 'seed': expected a value of type int in [0, inf], got a double 2.5");
  EXPECT_EQ(d[2].loc.col, 49);
  EXPECT_EQ(
      d[2].message,
      "node 'camera' parameter 'depth_max_m': expected a value of type double in [0.1, 10], got a string "
      "'deep'");
  EXPECT_EQ(d[3].loc.line, 8);
  EXPECT_EQ(d[3].loc.col, 24);
  EXPECT_EQ(d[3].message, "node 'sift' parameter 'upright': expected a value of type bool, got an int 1");
  EXPECT_EQ(d[4].loc.col, 35);
  EXPECT_EQ(d[4].message,
            "node 'sift' parameter 'sigmas': expected a value of type list<double>, got a list containing a "
            "string 'x'");
}

TEST_F(LoaderTest, OutOfRangeAndNotInChoices) {
  const auto d = errors(R"(graph: g
nodes:
  camera:
    type: cam
    params:
      depth_max_m: 20
      scene: kitchen
)");
  ASSERT_EQ(d.size(), 2u) << dump(d);
  EXPECT_EQ(d[0].loc.line, 6);
  EXPECT_EQ(d[0].loc.col, 20);
  EXPECT_EQ(d[0].message,
            "node 'camera' parameter 'depth_max_m' is 20, expected a value of type double in [0.1, 10]");
  EXPECT_EQ(d[1].loc.line, 7);
  EXPECT_EQ(d[1].loc.col, 14);
  EXPECT_EQ(d[1].message, "node 'camera' parameter 'scene' is 'kitchen', expected one of 'corridor', 'room'");
}

TEST_F(LoaderTest, MissingRequiredParam) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
  sift:
    type: feat
    inputs: { frame: camera.frame }
  match:
    type: matcher
    inputs: { keypoints: sift.keypoints }
  out:
    type: writer
    inputs: { in: match.matches }
)");
  EXPECT_EQ(d.loc.line, 11);
  EXPECT_EQ(d.loc.col, 3);
  EXPECT_EQ(
      d.message,
      "node 'out' (type writer) is missing required parameter 'path' (a value of type string: output file)");
}

TEST_F(LoaderTest, EdgeTypeMismatchNamesBothTypes) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
  sift:
    type: feat
    inputs: { frame: camera.frame }
  match:
    type: matcher
    inputs:
      keypoints: camera.frame
)");
  EXPECT_EQ(d.loc.line, 11);
  EXPECT_EQ(d.loc.col, 18);
  EXPECT_EQ(d.message, "node 'match' input 'keypoints' expects Keypoints, 'camera.frame' gives RgbdFrame");
}

TEST_F(LoaderTest, MissingRequiredInput) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
  sift:
    type: feat
)");
  EXPECT_EQ(d.loc.line, 5);
  EXPECT_EQ(d.loc.col, 3);
  EXPECT_EQ(
      d.message,
      "node 'sift' (type feat) input 'frame' is not connected: expected an output of type RgbdFrame (inputs: "
      "{ frame: node.port })");
}

TEST_F(LoaderTest, OptionalInputMayStayUnconnected) {
  const GraphDef g = load(kChain);  // matcher.pose is optional and unconnected
  EXPECT_EQ(g.edges.size(), 3u);
}

TEST_F(LoaderTest, CycleNamesItsNodesInOrder) {
  const Diagnostic d = error(R"(graph: g
nodes:
  a:
    type: pass
    inputs: { in: c.out }
  b:
    type: pass
    inputs: { in: a.out }
  c:
    type: pass
    inputs: { in: b.out }
)");
  EXPECT_EQ(d.loc.line, 5);
  EXPECT_EQ(d.loc.col, 19);
  EXPECT_EQ(d.message, "cycle in the graph: a -> b -> c -> a (edge c.out -> a.in closes it)");
}

TEST_F(LoaderTest, SelfLoopIsACycle) {
  const Diagnostic d = error("graph: g\nnodes:\n  a:\n    type: pass\n    inputs: { in: a.out }\n");
  EXPECT_EQ(d.loc.line, 5);
  EXPECT_EQ(d.message, "cycle in the graph: a -> a (edge a.out -> a.in closes it)");
}

TEST_F(LoaderTest, DuplicateNodeName) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
  camera:
    type: cam
)");
  EXPECT_EQ(d.loc.line, 5);
  EXPECT_EQ(d.loc.col, 3);
  EXPECT_EQ(d.message, "duplicate node name 'camera' (first defined at line 3)");
}

TEST_F(LoaderTest, DuplicateInputKeyIsReportedOnce) {
  const auto d = errors(R"(graph: g
nodes:
  camera:
    type: cam
  sift:
    type: feat
    inputs:
      frame: camera.frame
      frame: camera.frame
)");
  ASSERT_EQ(d.size(), 1u) << dump(d);
  EXPECT_EQ(d[0].loc.line, 9);
  EXPECT_EQ(d[0].loc.col, 7);
  EXPECT_EQ(d[0].message, "duplicate key 'frame' (first at line 8)");
}

TEST_F(LoaderTest, BadNodeName) {
  const Diagnostic d = error("graph: g\nnodes:\n  cam.era:\n    type: cam\n");
  EXPECT_EQ(d.loc.line, 3);
  EXPECT_EQ(d.loc.col, 3);
  EXPECT_EQ(
      d.message,
      "bad node name 'cam.era': expected letters, digits, '_' or '-', starting with a letter or '_' (at "
      "most 64 characters)");
}

TEST_F(LoaderTest, BadQueuePolicy) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
  sift:
    type: feat
    inputs:
      frame: { from: camera.frame, policy: drop_newest }
)");
  EXPECT_EQ(d.loc.line, 8);
  EXPECT_EQ(d.loc.col, 44);
  EXPECT_EQ(
      d.message,
      "'nodes.sift.inputs.frame.policy': expected a queue policy: block, drop_oldest or latest, got a string "
      "'drop_newest' (did you mean 'drop_oldest'?)");
}

TEST_F(LoaderTest, BadDefaultPolicy) {
  const Diagnostic d = error("graph: g\ndefaults: { policy: fifo }\nnodes:\n  camera:\n    type: cam\n");
  EXPECT_EQ(d.loc.line, 2);
  EXPECT_EQ(d.loc.col, 21);
  EXPECT_EQ(d.message,
            "'defaults.policy': expected a queue policy: block, drop_oldest or latest, got a string 'fifo'");
}

TEST_F(LoaderTest, QueueSizeOutOfRange) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
  sift:
    type: feat
    inputs:
      frame: { from: camera.frame, queue: 0 }
)");
  EXPECT_EQ(d.loc.line, 8);
  EXPECT_EQ(d.loc.col, 43);
  EXPECT_EQ(
      d.message,
      "'nodes.sift.inputs.frame.queue': expected a queue capacity: an integer in [1, 65536] (messages), got "
      "an int 0");
}

TEST_F(LoaderTest, ParallelOnAStatefulNode) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
  sift:
    type: feat
    parallel: 2
    inputs: { frame: camera.frame }
  match:
    type: matcher
    parallel: 3
    inputs: { keypoints: sift.keypoints }
)");
  EXPECT_EQ(d.loc.line, 11);
  EXPECT_EQ(d.loc.col, 15);
  EXPECT_EQ(
      d.message,
      "node 'match' (type matcher) cannot run 'parallel: 3': only stateless node types may run as parallel "
      "instances");
}

TEST_F(LoaderTest, UnknownExtension) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
extensions:
  recordr: { domain: 0 }
)");
  EXPECT_EQ(d.loc.line, 6);
  EXPECT_EQ(d.loc.col, 3);
  EXPECT_EQ(d.message, "unknown extension 'recordr' (did you mean 'recorder'?)");
}

TEST_F(LoaderTest, BadAlign) {
  const Diagnostic d = error("graph: g\nnodes:\n  camera:\n    type: cam\n    align: stmp\n");
  EXPECT_EQ(d.loc.line, 5);
  EXPECT_EQ(d.loc.col, 12);
  EXPECT_EQ(
      d.message,
      "'nodes.camera.align': expected an alignment: seq, stamp, any, or { by: seq|stamp|any, tolerance_ms: T "
      "}, got a string 'stmp' (did you mean 'stamp'?)");
}

// ---------------------------------------------------------------------------
// Structural (schema) errors

TEST_F(LoaderTest, SchemaMissingType) {
  const Diagnostic d = error("graph: g\nnodes:\n  camera:\n    params: { seed: 1 }\n");
  EXPECT_EQ(d.loc.line, 3);
  EXPECT_EQ(d.loc.col, 3);
  EXPECT_EQ(d.message,
            "'nodes.camera' is missing required key 'type' (a node type name (see `rgbdflow nodes`))");
}

TEST_F(LoaderTest, SchemaUnknownKeySuggestsClosest) {
  const Diagnostic d = error("graph: g\nnodes:\n  camera:\n    type: cam\n    parms: { seed: 1 }\n");
  EXPECT_EQ(d.loc.line, 5);
  EXPECT_EQ(d.loc.col, 5);
  EXPECT_EQ(d.message,
            "unknown key 'parms' in 'nodes.camera' (did you mean 'params'?); expected one of: align, inputs, "
            "parallel, params, record, type");
}

TEST_F(LoaderTest, UnknownKeySuggestsAnOwnedOne) {
  const Diagnostic d = error("graph: g\nnodes:\n  camera:\n    type: cam\n    recrd: { frame: f.txt }\n");
  EXPECT_EQ(d.loc.line, 5);
  EXPECT_EQ(d.loc.col, 5);
  EXPECT_EQ(d.message.rfind("unknown key 'recrd' in 'nodes.camera' (did you mean 'record'?)", 0), 0u)
      << d.message;
}

TEST_F(LoaderTest, SchemaWrongValueType) {
  const Diagnostic d = error("graph: g\nnodes:\n  camera:\n    type: cam\n    parallel: two\n");
  EXPECT_EQ(d.loc.line, 5);
  EXPECT_EQ(d.loc.col, 15);
  EXPECT_EQ(d.message,
            "'nodes.camera.parallel': expected a number of parallel instances: an integer in [1, 256], got a "
            "string 'two'");
}

TEST_F(LoaderTest, SchemaBadInputShape) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
  sift:
    type: feat
    inputs:
      frame: [camera.frame]
)");
  EXPECT_EQ(d.loc.line, 8);
  EXPECT_EQ(d.loc.col, 14);
  EXPECT_EQ(
      d.message.rfind("'nodes.sift.inputs.frame': expected an input source: 'node.port' or { from: ", 0), 0u)
      << d.message;
  EXPECT_NE(d.message.find("got a list"), std::string::npos);
}

TEST_F(LoaderTest, SchemaMissingNodesAndTopLevelTypo) {
  const auto d = errors("graph: g\nnode:\n  camera:\n    type: cam\n");
  ASSERT_EQ(d.size(), 2u) << dump(d);
  EXPECT_EQ(d[0].loc.line, 1);
  EXPECT_EQ(d[0].message.rfind("missing required key 'nodes'", 0), 0u) << d[0].message;
  EXPECT_EQ(d[1].loc.line, 2);
  EXPECT_EQ(d[1].loc.col, 1);
  EXPECT_EQ(d[1].message.rfind("unknown key 'node' (did you mean 'nodes'?)", 0), 0u) << d[1].message;
}

TEST_F(LoaderTest, YamlSyntaxErrorHasItsLine) {
  const Diagnostic d = error("graph: g\nnodes:\n  camera:\n    type: cam\n    params: { seed: 1\n");
  EXPECT_EQ(d.loc.file, "g.yaml");
  EXPECT_GE(d.loc.line, 5);
  EXPECT_EQ(d.message.rfind("invalid YAML: ", 0), 0u) << d.message;
}

TEST_F(LoaderTest, NotAMapping) {
  const Diagnostic d = error("- a\n- b\n");
  EXPECT_EQ(d.loc.line, 1);
  EXPECT_EQ(d.message, "expected a graph: a mapping with 'graph' and 'nodes', got a list");
}

TEST_F(LoaderTest, QuotedReferenceColumnsAccountForTheQuote) {
  const Diagnostic d = error(R"(graph: g
nodes:
  camera:
    type: cam
  sift:
    type: feat
    inputs: { frame: "camera.fram" }
)");
  EXPECT_EQ(d.loc.line, 7);
  EXPECT_EQ(d.loc.col, 30);  // the 'fram' inside the quotes
}

TEST_F(LoaderTest, SchemaLocationCanBeOverridden) {
  ::setenv("RGBDFLOW_SCHEMA", "/nonexistent/graph.schema.json", 1);
  try {
    load(kChain);
    ADD_FAILURE() << "expected a GraphError";
  } catch (const GraphError& e) {
    EXPECT_EQ(e.diagnostics().at(0).str(),
              "/nonexistent/graph.schema.json: error: cannot read the graph schema");
  }
  ::unsetenv("RGBDFLOW_SCHEMA");
  EXPECT_NO_THROW(load(kChain));
}

// ---------------------------------------------------------------------------
// Overrides

TEST_F(LoaderTest, OverrideErrors) {
  LoadOptions o;
  o.overrides = {"camera.seed=abc", "camra.seed=1", "camera.sed=1", "seed=1"};
  const auto d = errors(kChain, o);
  ASSERT_EQ(d.size(), 4u) << dump(d);
  EXPECT_EQ(d[0].str(),
            "--set camera.seed=abc: error: node 'camera' parameter 'seed': expected a value of type "
            "int in [0, inf], got a string 'abc' (from --set)");
  EXPECT_EQ(d[1].str(),
            "--set camra.seed=1: error: override of unknown node 'camra' (did you mean 'camera'?)");
  EXPECT_EQ(
      d[2].str(),
      "--set camera.sed=1: error: node 'camera' (type cam) has no parameter 'sed' (did you mean 'seed'?); "
      "parameters: scene, depth_max_m, seed");
  EXPECT_EQ(d[3].str(), "--set seed=1: error: bad override 'seed=1': expected node.param=value");
}

TEST_F(LoaderTest, OverrideOutOfRange) {
  LoadOptions o;
  o.overrides = {"match.ratio=1.5"};
  const Diagnostic d = error(kChain, o);
  EXPECT_EQ(d.loc.file, "--set match.ratio=1.5");
  EXPECT_EQ(d.message,
            "node 'match' parameter 'ratio' is 1.5, expected a value of type double in [0, 1] (from --set)");
}

TEST_F(LoaderTest, OverrideValuesAreHeldToTheAliasLimits) {
  // An override's value is converted like the file (to_json), within the same limits;
  // one past them is reported at the override, and the other problems still are.
  LoadOptions o;
  const std::string deep = std::string(70, '[') + std::string(70, ']');
  o.overrides = {"camera.seed=" + deep, "camera.sed=1"};
  const auto d = errors(kChain, o);
  ASSERT_EQ(d.size(), 2u) << dump(d);
  EXPECT_EQ(d[0].str(),
            "--set camera.seed=" + deep +
                ": error: bad override value: the graph file nests deeper than 64 levels (aliases "
                "counted at every use)");
  EXPECT_EQ(d[1].loc.file, "--set camera.sed=1");
}

// ---------------------------------------------------------------------------
// All diagnostics at once, in file order

TEST_F(LoaderTest, CollectsEveryDiagnosticInFileOrder) {
  const auto d = errors(R"(graph: g
nodes:
  camera:
    type: cam
    params: { seed: -1 }
  sift:
    type: feet
    inputs: { frame: camera.frame }
  match:
    type: matcher
    inputs:
      keypoints: { from: camera.frame, policy: fast }
  out:
    type: writer
    params: { path: x, mode: 2 }
    inputs: { in: match.matches }
)");
  ASSERT_EQ(d.size(), 5u) << dump(d);
  EXPECT_EQ(d[0].loc.line, 5);   // seed out of range
  EXPECT_EQ(d[1].loc.line, 7);   // unknown type feet
  EXPECT_EQ(d[2].loc.line, 12);  // the type mismatch (col 26) ...
  EXPECT_EQ(d[3].loc.line, 12);  // ... and the bad policy, sorted by column
  EXPECT_LT(d[2].loc.col, d[3].loc.col);
  EXPECT_EQ(d[4].loc.line, 15);  // unknown param mode
  EXPECT_NE(d[1].message.find("did you mean 'feat'?"), std::string::npos);
  EXPECT_NE(d[2].message.find("expects Keypoints, 'camera.frame' gives RgbdFrame"), std::string::npos)
      << d[2].message;
  EXPECT_NE(d[3].message.find("expected a queue policy: block, drop_oldest or latest, got a string 'fast'"),
            std::string::npos)
      << d[3].message;
}

}  // namespace
