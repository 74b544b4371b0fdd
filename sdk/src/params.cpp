// Parameter values, types and checks.
#include "rgbdflow/graph/params.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace rgbdflow {

const char* param_type_name(ParamType type) {
  static constexpr const char* kNames[] = {"bool", "int", "double", "string", "list<double>"};
  return kNames[static_cast<int>(type)];
}

// ParamValue's alternatives are in ParamType's order.
static_assert(std::is_same_v<std::variant_alternative_t<4, ParamValue>, std::vector<double>>);
ParamType param_value_type(const ParamValue& value) { return static_cast<ParamType>(value.index()); }

std::string param_value_str(const ParamValue& value) {
  std::ostringstream s;
  std::visit(
      [&s](const auto& v) {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, bool>) {
          s << (v ? "true" : "false");
        } else if constexpr (std::is_same_v<V, std::vector<double>>) {
          s << '[';
          for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
          s << ']';
        } else if constexpr (std::is_same_v<V, std::string>) {
          s << '\'' << v << '\'';
        } else {
          s << v;
        }
      },
      value);
  return s.str();
}

namespace {
std::string format_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

std::string ParamSpec::check(const ParamValue& value) const {
  const ParamType given = param_value_type(value);
  const bool numeric_ok = type == ParamType::kDouble && given == ParamType::kInt;
  std::string expected = integer_list ? std::string("a list of integers")
                                      : std::string("a value of type ") + param_type_name(type);
  if (min || max) {
    expected += " in [" + (min ? format_number(*min) : std::string("-inf")) + ", " +
                (max ? format_number(*max) : std::string("inf")) + "]";
  }
  if (!choices.empty()) {
    expected = "one of";
    for (std::size_t i = 0; i < choices.size(); ++i) expected += (i ? ", '" : " '") + choices[i] + "'";
  }
  if (given != type && !numeric_ok) return expected;
  double number = 0;
  if (const auto* i = std::get_if<std::int64_t>(&value)) number = static_cast<double>(*i);
  if (const auto* d = std::get_if<double>(&value)) number = *d;
  if (given == ParamType::kInt || given == ParamType::kDouble) {
    if (!std::isfinite(number) || (min && number < *min) || (max && number > *max)) return expected;
  }
  if (const auto* i = std::get_if<std::int64_t>(&value); i && type == ParamType::kInt) {
    if (*i < int_min || *i > int_max) {
      // The declared range narrowed to what the C++ type holds, as integers.
      const std::int64_t lo =
          min && *min > static_cast<double>(int_min) ? static_cast<std::int64_t>(*min) : int_min;
      const std::int64_t hi =
          max && *max < static_cast<double>(int_max) ? static_cast<std::int64_t>(*max) : int_max;
      const bool is32 = int_min == std::numeric_limits<std::int32_t>::min() &&
                        int_max == std::numeric_limits<std::int32_t>::max();
      return "a value of type int in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]" +
             (is32 ? " (it is read as a 32-bit int)" : "");
    }
  }
  if (const auto* list = std::get_if<std::vector<double>>(&value)) {
    for (double x : *list) {
      if ((min && x < *min) || (max && x > *max)) return expected + " (every element)";
      if (integer_list && (x != std::floor(x) || std::abs(x) > std::numeric_limits<int>::max()))
        return expected;
    }
  }
  if (const auto* str = std::get_if<std::string>(&value); str && !choices.empty()) {
    bool found = false;
    for (const auto& c : choices) found = found || c == *str;
    if (!found) return expected;
  }
  return {};
}

std::string ParamSpec::accept(ParamValue& value) const {
  if (const auto* i = std::get_if<std::int64_t>(&value); i && type == ParamType::kDouble)
    value = static_cast<double>(*i);
  return check(value);
}

const ParamValue& Params::at(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw std::out_of_range("parameter '" + name + "' is not declared");
  return it->second;
}

void Params::bind_into(std::type_index owner, void* object) const {
  bool any = false;
  if (bindings_) {
    for (const ParamBinding& b : *bindings_) {
      if (b.owner != owner) continue;
      b.assign(*this, object);
      any = true;
    }
  }
  if (!any)
    throw std::logic_error(
        std::string("Params::bind: no parameter of this node is declared on a member of ") + owner.name());
}

}  // namespace rgbdflow
