// Test harness: one node, its real plugin, single-threaded, same alignment as the executor.
#include "rgbdflow/graph/harness.hpp"

#include <chrono>

#include "rgbdflow/graph/align.hpp"
#include "rgbdflow/graph/plugin_loader.hpp"

namespace rgbdflow {

namespace {

class HarnessContext final : public Context {
 public:
  HarnessContext(const NodeSpec& spec, const std::vector<Packet>& inputs, Header header,
                 std::vector<std::vector<Packet>>& outputs, std::vector<std::string>& warnings)
      : spec_(spec), inputs_(inputs), header_(std::move(header)), outputs_(outputs), warnings_(warnings) {}

  [[nodiscard]] const Header& header() const override { return header_; }
  void finish() override { finished_ = true; }
  [[nodiscard]] bool stop_requested() const override { return false; }
  void warn(const std::string& message) override { warnings_.push_back(message); }
  [[nodiscard]] bool finished() const { return finished_; }

 protected:
  [[nodiscard]] const Packet* input_packet(const PortDecl* port) const override {
    const int i = spec_.input_index(port);
    if (i < 0 || static_cast<std::size_t>(i) >= inputs_.size() || inputs_[i].empty()) return nullptr;
    return &inputs_[i];
  }
  void emit_packet(const PortDecl* port, Packet packet) override {
    const int i = spec_.output_index(port);
    if (i < 0) throw std::logic_error(std::string("emit on undeclared output port '") + port->name + "'");
    outputs_[i].push_back(std::move(packet));
  }

 private:
  const NodeSpec& spec_;
  const std::vector<Packet>& inputs_;
  Header header_;
  std::vector<std::vector<Packet>>& outputs_;
  std::vector<std::string>& warnings_;
  bool finished_ = false;
};

}  // namespace

struct Harness::Impl {
  PluginLoader loader;
  Registry registry;
  const NodeType* type = nullptr;
  std::unique_ptr<Node> node;
  std::vector<std::deque<detail::QueuedPacket>> queues;
  std::vector<detail::InputView> views;
  std::vector<std::uint64_t> dropped;
  std::vector<std::vector<Packet>> outputs;
  std::vector<std::string> warnings;
  std::vector<bool> used;  // inputs that received anything or were closed: "connected"
  AlignBy align = AlignBy::kSeq;
  double tolerance_s = 0;
  std::uint64_t source_seq = 0;
  bool finished = false;
  bool flushed = false;

  [[nodiscard]] int input_index(const std::string& name) const {
    const PortSpec* p = type->spec.find_input(name);
    if (!p) {
      std::string valid;
      for (const auto& in : type->spec.inputs()) valid += (valid.empty() ? "" : ", ") + in.name;
      throw std::invalid_argument("node type '" + type->name + "' has no input '" + name +
                                  "' (inputs: " + valid + ")");
    }
    return static_cast<int>(p - type->spec.inputs().data());
  }
};

Harness::Harness(const std::string& type, const std::map<std::string, ParamValue>& params,
                 const std::string& output_dir)
    : impl_(std::make_unique<Impl>()) {
  Impl& im = *impl_;
  if (!im.loader.load_node_type(type, im.registry)) {
    std::string path;
    for (const auto& p : im.loader.search_path()) path += (path.empty() ? "" : ":") + p;
    throw PluginError("no plugin for node type '" + type + "' (rgbdflow_node_" + type +
                      ".so) on the search path " + path);
  }
  im.type = im.registry.find(type);
  const NodeSpec& spec = im.type->spec;
  std::vector<Diagnostic> problems;
  SourceLoc loc{"<harness>", 0, 0};
  std::map<std::string, ParamValue> values;
  for (const auto& [name, value] : params) {
    const ParamSpec* p = spec.find_param(name);
    ParamValue v = value;
    if (!p) {
      problems.push_back({loc, "node type '" + type + "' has no parameter '" + name + "'"});
    } else if (const std::string expected = p->accept(v); !expected.empty()) {
      problems.push_back(
          {loc, "parameter '" + name + "': expected " + expected + ", got " + param_value_str(value)});
    } else {
      values[name] = std::move(v);
    }
  }
  for (const auto& name : spec.fill_defaults(values))
    if (!params.count(name)) problems.push_back({loc, "required parameter '" + name + "' is not set"});
  if (!problems.empty()) throw GraphError(problems);

  NodeConfig cfg;
  cfg.name = type;
  cfg.type = type;
  cfg.params = Params(values);
  cfg.output_dir = output_dir;
  for (const auto& in : spec.inputs()) cfg.connected_inputs.push_back(in.name);
  im.node = im.type->create(cfg);
  const std::size_t n_in = spec.inputs().size();
  im.queues.resize(n_in);
  im.views.resize(n_in);
  im.dropped.assign(n_in, 0);
  im.used.assign(n_in, false);
  im.outputs.resize(spec.outputs().size());
  for (std::size_t i = 0; i < n_in; ++i) {
    im.views[i].optional = spec.inputs()[i].optional;
    im.views[i].alone = spec.inputs()[i].joins == Joins::kAlone;
    im.views[i].dropped_unmatched = &im.dropped[i];
  }
}

Harness::~Harness() = default;

void Harness::push_packet(const std::string& input, Packet packet) {
  const int i = impl_->input_index(input);
  if (packet.type() != impl_->type->spec.inputs()[i].type)
    throw std::invalid_argument("input '" + input + "' expects " + impl_->type->spec.inputs()[i].type +
                                ", got " + std::string(packet.type()));
  impl_->used[i] = true;
  impl_->views[i].queue = &impl_->queues[i];
  impl_->queues[i].push_back({std::move(packet), detail::Clock::now()});
}

void Harness::close(const std::string& input) {
  const int i = impl_->input_index(input);
  impl_->used[i] = true;
  impl_->views[i].queue = &impl_->queues[i];
  impl_->views[i].ended = true;
}

bool Harness::step() {
  Impl& im = *impl_;
  if (im.finished || im.flushed) return false;
  std::vector<Packet> inputs(im.type->spec.inputs().size());
  Header header;
  if (im.type->spec.is_source()) {
    header.seq = im.source_seq++;
    header.stamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
    header.frame_id = im.type->name;
  } else {
    std::vector<detail::Clock::time_point> enqueued;
    if (detail::align_step(im.views, im.align, im.tolerance_s, inputs, enqueued) !=
        detail::AlignOutcome::kStep)
      return false;
    for (const auto& p : inputs)
      if (!p.empty()) {
        header = p.header();
        break;
      }
  }
  HarnessContext ctx(im.type->spec, inputs, header, im.outputs, im.warnings);
  im.node->process(ctx);
  if (ctx.finished()) im.finished = true;
  return true;
}

void Harness::run(std::size_t max_steps, bool flush) {
  Impl& im = *impl_;
  for (std::size_t i = 0; i < im.views.size(); ++i) {
    if (im.views[i].queue) im.views[i].ended = true;  // everything pushed has arrived
  }
  std::size_t steps = 0;
  while (steps < max_steps && step()) ++steps;
  if (flush && !im.flushed) {
    std::vector<Packet> none(im.type->spec.inputs().size());
    Header header;
    header.frame_id = im.type->name;
    HarnessContext ctx(im.type->spec, none, header, im.outputs, im.warnings);
    im.node->flush(ctx);
    im.flushed = true;
  }
}

const std::vector<Packet>& Harness::packets(const std::string& output) const {
  const PortSpec* p = impl_->type->spec.find_output(output);
  if (!p) throw std::invalid_argument("node type '" + impl_->type->name + "' has no output '" + output + "'");
  return impl_->outputs[static_cast<std::size_t>(p - impl_->type->spec.outputs().data())];
}

const std::vector<std::string>& Harness::warnings() const { return impl_->warnings; }
const NodeSpec& Harness::spec() const { return impl_->type->spec; }
bool Harness::finished() const { return impl_->finished; }
void Harness::set_align(AlignBy by, double tolerance_s) {
  impl_->align = by;
  impl_->tolerance_s = tolerance_s;
}

}  // namespace rgbdflow
