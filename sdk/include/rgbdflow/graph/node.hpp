// The node API. A node declares its typed ports, parameters and traits once, in a
// static `describe(NodeSpec&)`, and does its work in `process(Context&)`.
//
//   class Scale : public rgbdflow::Node {
//    public:
//     static constexpr rgbdflow::Input<double> kIn{"in", "value to scale"};
//     static constexpr rgbdflow::Output<double> kOut{"out", "scaled value"};
//     static void describe(rgbdflow::NodeSpec& s) {
//       s.doc("Multiplies every value by a factor.").traits(rgbdflow::kStateless);
//       s.input(kIn).output(kOut);
//       s.param(&ScaleOptions::factor, "factor", "multiplier").range(-10, 10);
//     }
//     explicit Scale(const rgbdflow::NodeConfig& c) : o_(c.params.bind<ScaleOptions>()) {}
//     void process(rgbdflow::Context& ctx) override {
//       ctx.emit(kOut, *ctx.get(kIn) * o_.factor);
//     }
//    private:
//     ScaleOptions o_;  // struct ScaleOptions { double factor = 2.0; };
//   };
//   RGBDFLOW_NODE(Scale, "scale")
//
// A parameter is declared once, on the member of an options struct (usually the
// algorithm's own): its type is the member's, its default the member's initialiser,
// and bind<Options>() gives the struct with the instance's values.
//
// Rules: process() never blocks on a queue, never owns threads, never touches
// process-global state; ports are typed constants, never looked up by string.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <typeindex>
#include <utility>
#include <vector>

#include "rgbdflow/graph/error.hpp"
#include "rgbdflow/graph/message.hpp"
#include "rgbdflow/graph/params.hpp"

namespace rgbdflow {

/// Bumped whenever a change to the headers breaks binary compatibility of plugins.
inline constexpr int kAbiVersion = 6;

enum Traits : unsigned {
  kNoTraits = 0,
  kSource = 1u << 0,     ///< no inputs; process() is called until ctx.finish()
  kSink = 1u << 1,       ///< writes results; flush() is always called, also on error/Ctrl-C
  kStateless = 1u << 2,  ///< process() depends only on its inputs: may run as `parallel: N`
};

/// How an output port's progress bound moves: what a consumer that aligns its inputs
/// by seq or stamp may conclude when the port has not emitted for an input.
enum class Emits : unsigned char {
  /// A step that emits nothing on the port skips its input: a consumer waiting for a
  /// partner of that seq goes on at once. Right for nodes that answer each input in
  /// the same step (or never).
  kPerStep,
  /// The node may emit for an input in a later step (it buffers, e.g. until a
  /// registration arrives). The bound moves only with what the port emits (in seq
  /// order), with Context::release(), and at end of stream, so a consumer's join waits
  /// for the message instead of pairing its partner with nothing.
  kLater,
};

/// How an input port takes part in the node's alignment (`align:` seq or stamp).
enum class Joins : unsigned char {
  kAligned,  ///< joined with the other inputs of a step (by seq or stamp)
  /// Joined with nothing: each message is a step of its own (every other input absent),
  /// taken as soon as it arrives, and the node flushes only after this input ended —
  /// also after its aligned inputs ended. For what a producer emits at its end of
  /// stream for seqs long consumed (e.g. trajectory.final_pose), which a seq join
  /// could never pair any more. Optional inputs only.
  kAlone,
};

struct PortDecl {
  const char* name;
  const char* doc;
  bool optional;                  ///< an input that may stay unconnected (get() returns nullptr)
  Emits emits = Emits::kPerStep;  ///< outputs only
  Joins joins = Joins::kAligned;  ///< inputs only
};

template <class T>
struct Input : PortDecl {
  using type = T;
  constexpr Input(const char* n, const char* d = "", bool opt = false, Joins j = Joins::kAligned)
      : PortDecl{n, d, opt || j == Joins::kAlone, Emits::kPerStep, j} {}
};

template <class T>
struct Output : PortDecl {
  using type = T;
  constexpr Output(const char* n, const char* d = "", Emits e = Emits::kPerStep) : PortDecl{n, d, false, e} {}
};

struct PortSpec {
  const PortDecl* decl;  ///< identity of the port constant in the plugin
  std::string name;
  std::string type;  ///< payload type name
  std::string doc;
  bool optional = false;
  Emits emits = Emits::kPerStep;  ///< outputs: how the progress bound moves
  Joins joins = Joins::kAligned;  ///< inputs: joined with the others, or steps of its own
};

class NodeSpec;

/// Fluent refinement of a parameter just declared with NodeSpec::param().
class ParamBuilder {
 public:
  ParamBuilder(NodeSpec& spec, std::size_t index) : spec_(spec), index_(index) {}
  ParamBuilder& range(double min, double max);
  ParamBuilder& min(double min);
  ParamBuilder& max(double max);
  ParamBuilder& unit(std::string unit);
  ParamBuilder& choices(std::vector<std::string> choices);
  /// A list<double> parameter whose elements must be whole numbers.
  ParamBuilder& integer_list();

 private:
  ParamSpec& p();
  NodeSpec& spec_;
  std::size_t index_;
};

// --- Static parameter checks ------------------------------------------------------
// A node type's own constraints on its parameters that a range or a choice list cannot
// say (a list of 0 or 7 numbers, a non-empty topic, two parameters that exclude each
// other, a parameter that needs an input connected). `validate` and `run` call them on
// the instance's NodeConfig (validated parameters with defaults, connected inputs)
// before anything is constructed, and report each problem at the parameter's place
// in the graph file; the registry's factory calls them again before a constructor, so
// a node built another way (harness) is checked the same.
//
//   s.check([](const rgbdflow::NodeConfig& c, rgbdflow::ParamErrors& e) {
//     if (const auto n = c.params.get<std::vector<double>>("pose").size(); n != 0 && n != 7)
//       e.error("pose", "expected 0 or 7 numbers (tx ty tz qx qy qz qw), got " + std::to_string(n));
//   });

struct NodeConfig;

/// Problems found by a static check, each about one parameter.
class ParamErrors {
 public:
  struct Entry {
    std::string param;    ///< the parameter it is about (where it is reported)
    std::string message;  ///< what is wrong and what was expected
  };
  void error(std::string param, std::string message) {
    list_.push_back({std::move(param), std::move(message)});
  }
  [[nodiscard]] bool empty() const { return list_.empty(); }
  [[nodiscard]] const std::vector<Entry>& list() const { return list_; }

 private:
  std::vector<Entry> list_;
};

using ParamCheck = std::function<void(const NodeConfig& config, ParamErrors& errors)>;
// --- end of static parameter checks ----------------------------------------------

/// Everything the runtime, the loader, `inspect` and the harness know about a node type.
class NodeSpec {
 public:
  NodeSpec& doc(std::string text) {
    doc_ = std::move(text);
    return *this;
  }
  NodeSpec& traits(unsigned t) {
    traits_ = t;
    return *this;
  }

  template <class T>
  NodeSpec& input(const Input<T>& port) {
    inputs_.push_back({&port, port.name, std::string(PayloadName<T>::value), port.doc, port.optional,
                       Emits::kPerStep, port.joins});
    return *this;
  }
  template <class T>
  NodeSpec& output(const Output<T>& port) {
    outputs_.push_back({&port, port.name, std::string(PayloadName<T>::value), port.doc, false, port.emits});
    return *this;
  }

  /// Declares a parameter bound to a member of an options struct `O`: its type is the
  /// member's (bool, any integer, float/double, std::string, std::vector of
  /// double/float/int), its default the member's value in `O{}`; Params::bind<O>()
  /// returns an `O` holding the instance's values.
  ///   s.param(&TsdfOptions::voxel_m, "voxel_m", "voxel edge").range(1e-3, 1).unit("m");
  template <class O, class T>
  ParamBuilder param(T O::*member, const std::string& name, std::string doc);
  /// The same for an enum member; `names` gives each value's YAML name (the choices).
  ///   s.param(&IcpOptions::kernel, "kernel", {{"huber", Kernel::kHuber}, {"none", Kernel::kNone}}, "...");
  template <class O, class E>
  requires std::is_enum_v<E> ParamBuilder param(E O::*member, const std::string& name,
                                                std::vector<std::pair<std::string, E>> names,
                                                std::string doc);

  /// A parameter bound to a member that has no default: the graph must set it.
  template <class O, class T>
  ParamBuilder required_param(T O::*member, const std::string& name, std::string doc);

  /// Declares a parameter with a default. The C++ type of `def` gives its type.
  ParamBuilder param(const std::string& name, bool def, std::string doc);
  ParamBuilder param(const std::string& name, int def, std::string doc);
  ParamBuilder param(const std::string& name, std::int64_t def, std::string doc);
  ParamBuilder param(const std::string& name, double def, std::string doc);
  ParamBuilder param(const std::string& name, const char* def, std::string doc);
  ParamBuilder param(const std::string& name, std::string def, std::string doc);
  ParamBuilder param(const std::string& name, std::vector<double> def, std::string doc);
  /// Declares a parameter that has no default and must be set in the graph.
  ParamBuilder required_param(const std::string& name, ParamType type, std::string doc);
  /// Sets the default of every declared parameter `values` lacks; returns the
  /// required ones it still lacks.
  std::vector<std::string> fill_defaults(std::map<std::string, ParamValue>& values) const;
  /// Adds a static check of the parameters (see ParamCheck above); may be called repeatedly.
  NodeSpec& check(ParamCheck fn) {
    checks_.push_back(std::move(fn));
    return *this;
  }
  /// Runs every static check on `config`; a check that throws is reported as an error too.
  [[nodiscard]] ParamErrors check_params(const NodeConfig& config) const;

  [[nodiscard]] const std::string& doc() const { return doc_; }
  [[nodiscard]] unsigned traits() const { return traits_; }
  [[nodiscard]] bool is_source() const { return (traits_ & kSource) != 0; }
  [[nodiscard]] bool is_sink() const { return (traits_ & kSink) != 0; }
  [[nodiscard]] bool is_stateless() const { return (traits_ & kStateless) != 0; }
  /// Some output is declared Emits::kLater: the node buffers inputs and answers later.
  [[nodiscard]] bool holds_outputs() const;
  [[nodiscard]] const std::vector<PortSpec>& inputs() const { return inputs_; }
  [[nodiscard]] const std::vector<PortSpec>& outputs() const { return outputs_; }
  [[nodiscard]] const std::vector<ParamSpec>& params() const { return params_; }
  [[nodiscard]] const PortSpec* find_input(std::string_view name) const;
  [[nodiscard]] const PortSpec* find_output(std::string_view name) const;
  [[nodiscard]] const ParamSpec* find_param(std::string_view name) const;
  /// What Params::bind uses; attached to the parameters of every instance.
  [[nodiscard]] std::shared_ptr<const ParamBindings> bindings() const { return bindings_; }
  [[nodiscard]] int input_index(const PortDecl* decl) const;
  [[nodiscard]] int output_index(const PortDecl* decl) const;

 private:
  friend class ParamBuilder;
  ParamBuilder add_param(ParamSpec p);
  ParamBuilder int_param(const std::string& name, std::int64_t def, std::int64_t lo, std::int64_t hi,
                         std::string doc);
  void add_binding(std::type_index owner, const std::string& name,
                   std::function<void(const Params&, void*)> assign);
  std::shared_ptr<ParamBindings> bindings_ = std::make_shared<ParamBindings>();
  std::string doc_;
  unsigned traits_ = kNoTraits;
  std::vector<PortSpec> inputs_;
  std::vector<PortSpec> outputs_;
  std::vector<ParamSpec> params_;
  std::vector<ParamCheck> checks_;
};

/// What a node instance is constructed from.
struct NodeConfig {
  std::string name;        ///< instance name in the graph, e.g. "sift"
  std::string type;        ///< registered type, e.g. "sift"
  Params params;           ///< validated, defaults filled in
  std::string output_dir;  ///< where sinks write relative paths ("." by default)
  int instance = 0;        ///< index among `parallel: N` instances
  int instances = 1;
  /// Inputs connected in the graph (the harness counts every input as connected).
  std::vector<std::string> connected_inputs;

  [[nodiscard]] bool connected(const PortDecl& input) const;

  /// Resolves a path parameter against output_dir (absolute paths unchanged).
  [[nodiscard]] std::string output_path(const std::string& path) const;
};

namespace detail {
template <class T>
struct ParamList : std::false_type {};
template <class T>
struct ParamList<std::vector<T>> : std::bool_constant<std::is_arithmetic_v<T> && !std::is_same_v<T, bool>> {
  using element = T;
};
template <class T>
inline constexpr bool kUnsupportedParam = false;
}  // namespace detail

template <class O, class T>
ParamBuilder NodeSpec::param(T O::*member, const std::string& name, std::string doc) {
  static_assert(!std::is_enum_v<T>, "an enum parameter needs the names of its values");
  const O defaults{};
  const T& def = defaults.*member;
  auto assign = [member, name](const Params& p, void* o) {
    auto& field = static_cast<O*>(o)->*member;
    if constexpr (detail::ParamList<T>::value) {
      const auto list = p.get<std::vector<double>>(name);
      field.clear();
      for (const double x : list) field.push_back(static_cast<typename T::value_type>(x));
    } else {
      field = p.get<T>(name);
    }
  };
  add_binding(typeid(O), name, std::move(assign));
  if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>) {
    return param(name, def, std::move(doc));
  } else if constexpr (std::is_integral_v<T>) {
    // Limits of the member's type: a value outside them is an error, never wrapped.
    constexpr auto kHi = std::numeric_limits<std::int64_t>::max();
    const std::int64_t lo =
        std::is_signed_v<T> ? static_cast<std::int64_t>(std::numeric_limits<T>::min()) : 0;
    const std::int64_t hi =
        static_cast<std::uint64_t>(std::numeric_limits<T>::max()) > static_cast<std::uint64_t>(kHi)
            ? kHi
            : static_cast<std::int64_t>(std::numeric_limits<T>::max());
    return int_param(name, static_cast<std::int64_t>(def), lo, hi, std::move(doc));
  } else if constexpr (std::is_floating_point_v<T>) {
    return param(name, static_cast<double>(def), std::move(doc));
  } else if constexpr (detail::ParamList<T>::value) {
    ParamBuilder b = param(name, std::vector<double>(def.begin(), def.end()), std::move(doc));
    if constexpr (std::is_integral_v<typename detail::ParamList<T>::element>) b.integer_list();
    return b;
  } else {
    static_assert(detail::kUnsupportedParam<T>, "unsupported parameter member type");
  }
}

template <class O, class T>
ParamBuilder NodeSpec::required_param(T O::*member, const std::string& name, std::string doc) {
  ParamBuilder b = param(member, name, std::move(doc));
  for (auto& p : params_)
    if (p.name == name) p.default_value.reset();
  return b;
}

template <class O, class E>
requires std::is_enum_v<E> ParamBuilder NodeSpec::param(E O::*member, const std::string& name,
                                                        std::vector<std::pair<std::string, E>> names,
                                                        std::string doc) {
  const E def = O{}.*member;
  std::string def_name;
  std::vector<std::string> choices;
  for (const auto& [n, v] : names) {
    choices.push_back(n);
    if (v == def && def_name.empty()) def_name = n;
  }
  if (def_name.empty())
    throw std::logic_error("parameter '" + name + "': the member's default value has no name in the list");
  add_binding(typeid(O), name, [member, name, names](const Params& p, void* o) {
    const auto value = p.get<std::string>(name);
    for (const auto& [n, v] : names)
      if (n == value) static_cast<O*>(o)->*member = v;
  });
  ParamBuilder b = param(name, def_name, std::move(doc));
  b.choices(std::move(choices));
  return b;
}

/// The inputs of one step and the place to emit outputs. Owned by the runtime.
class Context {
 public:
  virtual ~Context() = default;

  /// The payload on `port` for this step, or nullptr (optional input unconnected,
  /// or no message for it in this step when the node aligns with `any`).
  template <class T>
  [[nodiscard]] std::shared_ptr<const T> get(const Input<T>& port) const {
    const Packet* p = input_packet(&port);
    return p ? std::static_pointer_cast<const T>(p->data()) : nullptr;
  }
  /// Header of the message on `port`; the step header if absent.
  [[nodiscard]] const Header& header_of(const PortDecl& port) const {
    const Packet* p = input_packet(&port);
    return p ? p->header() : header();
  }
  [[nodiscard]] bool has(const PortDecl& port) const { return input_packet(&port) != nullptr; }
  /// Header of this step: that of the first present input; for a source, the next
  /// sequence number and the current time (override fields before emitting).
  [[nodiscard]] virtual const Header& header() const = 0;

  template <class T>
  void emit(const Output<T>& port, std::shared_ptr<const T> value) {
    emit_packet(&port, make_packet<T>(header(), std::move(value)));
  }
  template <class T>
  void emit(const Output<T>& port, std::shared_ptr<const T> value, Header h) {
    emit_packet(&port, make_packet<T>(std::move(h), std::move(value)));
  }
  template <class T, class U>
  void emit(const Output<T>& port, U&& value) {
    emit(port, std::shared_ptr<const T>(std::make_shared<T>(std::forward<U>(value))));
  }
  template <class T, class U>
  void emit(const Output<T>& port, U&& value, Header h) {
    emit(port, std::shared_ptr<const T>(std::make_shared<T>(std::forward<U>(value))), std::move(h));
  }

  /// Sources: no more data. Called from process(); the graph drains and ends.
  virtual void finish() = 0;
  /// True once the graph is stopping (Ctrl-C, error elsewhere): sources should finish.
  [[nodiscard]] virtual bool stop_requested() const = 0;
  /// A counted warning shown in the run summary (e.g. a skipped corrupt frame).
  virtual void warn(const std::string& message) = 0;
  /// Sources: total number of messages when known, for the progress line and ETA.
  virtual void set_total(std::int64_t /*total*/) {}
  /// Ports declared Emits::kLater: the node will emit nothing more on `port` with a seq
  /// <= upto.seq (stamp <= upto.stamp_ns), e.g. it decided to skip buffered inputs.
  /// Consumers waiting for those partners go on. Ignored for Emits::kPerStep ports.
  void release(const PortDecl& port, const Header& upto) { release_bound(&port, upto); }
  /// How far `input` is complete when this step was formed: every message on it with a
  /// seq at or below the value has been given to this node (in this step or an earlier
  /// one) or will never come (the producer's progress bound, less what still waits in
  /// the queue). -1: nothing known yet; also an unconnected input and flush(). A node
  /// that answers in seq order reads it to answer seqs a partner stream has nothing for
  /// (`trajectory` with `release: answered`: the colour chain has passed frame k).
  [[nodiscard]] std::int64_t input_complete_upto(const PortDecl& input) const {
    return complete_upto(&input);
  }

 protected:
  [[nodiscard]] virtual const Packet* input_packet(const PortDecl* port) const = 0;
  [[nodiscard]] virtual std::int64_t complete_upto(const PortDecl* /*port*/) const { return -1; }
  virtual void emit_packet(const PortDecl* port, Packet packet) = 0;
  virtual void release_bound(const PortDecl* /*port*/, const Header& /*upto*/) {}
};

class Node {
 public:
  virtual ~Node() = default;
  /// One step: inputs aligned and ready; downstream has room for one message per output.
  virtual void process(Context& ctx) = 0;
  /// End of stream, error or interrupt: sinks write their files here; may emit.
  virtual void flush(Context& /*ctx*/) {}
};

using NodeFactory = std::function<std::unique_ptr<Node>(const NodeConfig&)>;

struct NodeType {
  std::string name;
  NodeSpec spec;
  NodeFactory create;
  std::string plugin_path;  ///< the shared object it came from ("" if built in)
};

}  // namespace rgbdflow
