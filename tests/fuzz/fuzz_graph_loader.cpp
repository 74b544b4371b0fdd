// libFuzzer target: YAML text -> the graph loader (YAML parse, JSON-schema check,
// node types, ports, payload types, parameters, edges, alignment, extensions).
// Node types are registered in-process with specs shaped like the real ones
// (sources, stateless and stateful nodes, optional inputs, sinks, every parameter
// type with ranges and choices). Any outcome but a GraphError is a finding.
#include <cstdint>
#include <string>

#include "rgbdflow/graph/error.hpp"
#include "rgbdflow/graph/extension.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/graph/registry.hpp"

namespace {

struct Frame {};
struct Keypoints {};

}  // namespace

RGBDFLOW_PAYLOAD(Frame, "RgbdFrame");
RGBDFLOW_PAYLOAD(Keypoints, "Keypoints");

namespace {

class Camera : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Output<Frame> kFrame{"frame", "frames"};
  static constexpr rgbdflow::Output<std::int64_t> kTruth{"truth", "truth"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Fuzz camera.").traits(rgbdflow::kSource);
    s.output(kFrame).output(kTruth);
    s.param("scene", "room", "scene").choices({"room", "corridor", "boxes"});
    s.param("frames", -1, "frames").min(-1);
    s.param("depth_max_m", 3.0, "max depth").range(0.1, 10.0).unit("m");
    s.param("seed", 7, "seed").min(0);
    s.param("rate_hz", 0.0, "pacing").range(0, 1e4).unit("Hz");
    s.param("path", "", "dataset");
  }
  explicit Camera(const rgbdflow::NodeConfig&) {}
  void process(rgbdflow::Context& ctx) override { ctx.finish(); }
};

class Feat : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<Frame> kFrame{"frame", "frame"};
  static constexpr rgbdflow::Output<Keypoints> kKeypoints{"keypoints", "keypoints"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Fuzz features.").traits(rgbdflow::kStateless);
    s.input(kFrame).output(kKeypoints);
    s.param("n_features", 500, "max").range(1, 10000);
    s.param("upright", false, "flag");
    s.param("sigmas", std::vector<double>{1.0, 2.0}, "list");
  }
  explicit Feat(const rgbdflow::NodeConfig&) {}
  void process(rgbdflow::Context&) override {}
};

class Matcher : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<Keypoints> kKeypoints{"keypoints", "keypoints"};
  static constexpr rgbdflow::Input<Frame> kFrame{"frame", "frame", true};
  static constexpr rgbdflow::Input<double> kPose{"pose", "prior", true};
  static constexpr rgbdflow::Output<std::int64_t> kMatches{"matches", "count"};
  static constexpr rgbdflow::Output<double> kPoseOut{"pose", "pose"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Fuzz matcher (stateful).");
    s.input(kKeypoints).input(kFrame).input(kPose).output(kMatches).output(kPoseOut);
    s.param("ratio", 0.8, "ratio").range(0.0, 1.0);
    s.param("mode", "weighted", "mode").choices({"weighted", "wta"});
  }
  explicit Matcher(const rgbdflow::NodeConfig&) {}
  void process(rgbdflow::Context&) override {}
};

class Writer : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<std::int64_t> kIn{"in", "values"};
  static constexpr rgbdflow::Input<double> kPose{"pose", "poses", true};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Fuzz sink.").traits(rgbdflow::kSink);
    s.input(kIn).input(kPose);
    s.required_param("path", rgbdflow::ParamType::kString, "file");
  }
  explicit Writer(const rgbdflow::NodeConfig&) {}
  void process(rgbdflow::Context&) override {}
};

// Owns the node key `publish:` with a schema of the real dds extension's shape, so
// that owned keys go through the schema and into the extension's sections.
class NullExtension : public rgbdflow::Extension {
 public:
  static std::vector<rgbdflow::NodeKey> node_keys() {
    return {{"publish", R"({"type": ["object", "null"], "additionalProperties": { "oneOf": [
      { "type": "string", "minLength": 1 },
      { "type": "object", "required": ["topic"], "properties": { "topic": { "type": "string", "minLength": 1 },
        "depth": { "type": "integer", "minimum": 1 } }, "additionalProperties": { "type": ["string", "number", "boolean"] } }
    ] } })"}};
  }
  void configure(const rgbdflow::ExtensionContext&) override {}
};

rgbdflow::Registry& registry() {
  static rgbdflow::Registry* r = [] {
    auto* reg = new rgbdflow::Registry();
    reg->add_node<Camera>("synthetic_rgbd");
    reg->add_node<Feat>("sift");
    reg->add_node<Matcher>("matcher");
    reg->add_node<Writer>("trajectory_writer");
    reg->add_extension<NullExtension>("dds");
    return reg;
  }();
  return *r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return -1;  // graph files are small; keeps each run fast
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  try {
    // No plugin loader: the registry is only read.
    (void)rgbdflow::load_graph_string(yaml, registry(), {}, "fuzz.yaml");
  } catch (const rgbdflow::GraphError&) {
    // the expected outcome for bad input: diagnostics with file:line:col
  }
  return 0;
}
