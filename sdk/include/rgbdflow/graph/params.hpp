// Node parameters: declared once with type, default, range, unit and doc; validated
// by the graph loader before any node is constructed.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <typeindex>
#include <variant>
#include <vector>

namespace rgbdflow {

enum class ParamType { kBool, kInt, kDouble, kString, kDoubleList };

/// Stable YAML-facing name: "bool", "int", "double", "string", "list<double>".
const char* param_type_name(ParamType type);

using ParamValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>>;

ParamType param_value_type(const ParamValue& value);
std::string param_value_str(const ParamValue& value);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::kDouble;
  std::optional<ParamValue> default_value;  ///< empty: the parameter is required
  std::optional<double> min;                ///< inclusive, numeric types only
  std::optional<double> max;                ///< inclusive, numeric types only
  std::vector<std::string> choices;         ///< allowed values, string type only
  std::string unit;                         ///< e.g. "m", "px", "ms"; empty if unitless
  std::string doc;
  /// Int parameters: limits of the C++ type the default was declared with (`int`:
  /// 32 bits, `std::int64_t`: 64 bits). A value outside them is an error, never wrapped.
  std::int64_t int_min = std::numeric_limits<std::int64_t>::min();
  std::int64_t int_max = std::numeric_limits<std::int64_t>::max();
  /// list<double> parameters bound to a list of integers: every element must be whole.
  bool integer_list = false;

  /// Empty when `value` is acceptable, else what was expected ("a double in [0, 1]").
  [[nodiscard]] std::string check(const ParamValue& value) const;
  /// A value given for this parameter (graph file, `--set`, harness): an int given for
  /// a double becomes a double, then check().
  [[nodiscard]] std::string accept(ParamValue& value) const;
};

class Params;

/// How one parameter reaches the member of an options struct it was declared with
/// (NodeSpec::param(&Options::member, ...)); made by NodeSpec, used by Params::bind.
struct ParamBinding {
  std::type_index owner;  ///< the options struct
  std::string name;
  std::function<void(const Params& params, void* owner)> assign;
};
using ParamBindings = std::vector<ParamBinding>;

/// The validated parameter values of one node instance (defaults filled in).
class Params {
 public:
  Params() = default;
  explicit Params(std::map<std::string, ParamValue> values) : values_(std::move(values)) {}

  template <class T>
  [[nodiscard]] T get(const std::string& name) const;

  /// The options struct `O` with every parameter declared on one of its members set
  /// to this instance's value; members no parameter binds keep their defaults. A node
  /// type that declared no parameter of `O` gets a std::logic_error (a programming
  /// error, found by the node's first test).
  template <class O>
  [[nodiscard]] O bind() const {
    O o{};
    bind_into(typeid(O), &o);
    return o;
  }
  /// Sets the bindings bind() uses (the runtime does, from the node type's spec,
  /// before its checks and its constructor see the parameters).
  void attach(std::shared_ptr<const ParamBindings> bindings) { bindings_ = std::move(bindings); }

  [[nodiscard]] bool has(const std::string& name) const { return values_.count(name) != 0; }
  void set(const std::string& name, ParamValue value) { values_[name] = std::move(value); }
  [[nodiscard]] const std::map<std::string, ParamValue>& values() const { return values_; }

 private:
  [[nodiscard]] const ParamValue& at(const std::string& name) const;
  void bind_into(std::type_index owner, void* object) const;
  std::map<std::string, ParamValue> values_;
  std::shared_ptr<const ParamBindings> bindings_;
};

template <class T>
T Params::get(const std::string& name) const {
  const ParamValue& v = at(name);
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, float>) {
    if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<T>(*i);
    return static_cast<T>(std::get<double>(v));
  } else if constexpr (std::is_same_v<T, bool>) {
    return std::get<bool>(v);
  } else if constexpr (std::is_integral_v<T>) {
    const std::int64_t i = std::get<std::int64_t>(v);
    // Never wraps: a value the loader let through for a wider declared type is refused here.
    if constexpr (std::is_signed_v<T>) {
      if (i < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
          i > static_cast<std::int64_t>(std::numeric_limits<T>::max()))
        throw std::out_of_range("parameter '" + name + "' = " + std::to_string(i) +
                                " does not fit the integer type it is read as");
    } else {
      if (i < 0 || static_cast<std::uint64_t>(i) > std::numeric_limits<T>::max())
        throw std::out_of_range("parameter '" + name + "' = " + std::to_string(i) +
                                " does not fit the integer type it is read as");
    }
    return static_cast<T>(i);
  } else {
    return std::get<T>(v);
  }
}

}  // namespace rgbdflow
