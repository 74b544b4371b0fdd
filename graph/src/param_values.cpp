// Parameter values from the graph file and `--set` overrides, checked against the
// node type's declarations (see semantic.hpp).
#include "semantic.hpp"

namespace rgbdflow::detail {

namespace {

// What `spec` expects, in the words of ParamSpec::check().
std::string param_expectation(const ParamSpec& spec) {
  const ParamValue wrong = spec.type == ParamType::kBool ? ParamValue(std::string()) : ParamValue(false);
  std::string e = spec.check(wrong);
  return e.empty() ? std::string("a value of type ") + param_type_name(spec.type) : e;
}

// YAML value -> ParamValue of the spec's type; nullopt (with `got`) when the YAML
// value is not of that type. An int literal is accepted for a double.
std::optional<ParamValue> to_param_value(const ParamSpec& spec, const YAML::Node& n, std::string& got) {
  got = describe_yaml(n);
  if (n.IsSequence()) {
    if (spec.type != ParamType::kDoubleList) return std::nullopt;
    std::vector<double> list;
    for (const auto& item : n) {
      const auto x = as_number(item);
      if (!x) {
        got = "a list containing " + describe_yaml(item);
        return std::nullopt;
      }
      list.push_back(*x);
    }
    return ParamValue(std::move(list));
  }
  if (!n.IsScalar()) return std::nullopt;
  const Scalar s = classify(n);
  switch (spec.type) {
    case ParamType::kBool:
      if (s.kind == Scalar::kBool) return ParamValue(s.b);
      break;
    case ParamType::kInt:
      if (s.kind == Scalar::kInt) return ParamValue(s.i);
      break;
    case ParamType::kDouble:
      if (s.kind == Scalar::kInt) return ParamValue(static_cast<double>(s.i));
      if (s.kind == Scalar::kDouble) return ParamValue(s.d);
      break;
    case ParamType::kString:
      if (s.kind == Scalar::kString) return ParamValue(s.s);
      break;
    case ParamType::kDoubleList:
      break;
  }
  return std::nullopt;
}

}  // namespace

Params bind_params(const NodeSpec& spec, const std::string& name, const std::string& type,
                   const YAML::Node& key, const YAML::Node& params, std::vector<Override>* overrides,
                   Diagnostics& diags, ParamPlaces& places) {
  const std::string who = "node '" + name + "'";
  const std::string who_typed = who + " (type " + type + ")";
  std::map<std::string, ParamValue> values;
  std::vector<std::string> param_names;
  for (const auto& p : spec.params()) param_names.push_back(p.name);
  auto check_value = [&](const ParamSpec& ps, const YAML::Node& v, auto&& report) {
    std::string got;
    auto value = to_param_value(ps, v, got);
    if (!value) {
      report(who + " parameter '" + ps.name + "': expected " + param_expectation(ps) + ", got " + got);
    } else if (std::string expected = ps.check(*value); !expected.empty()) {
      report(who + " parameter '" + ps.name + "' is " + param_value_str(*value) + ", expected " + expected);
    } else {
      values[ps.name] = std::move(*value);
    }
  };
  std::map<std::string, Override*> overridden;
  for (std::size_t i = 0; overrides && i < overrides->size(); ++i) {
    Override& o = (*overrides)[i];
    if (spec.find_param(o.param)) {
      overridden[o.param] = &o;  // the last override of a name wins
      o.used = true;
    }
  }
  const bool given = params && params.IsMap();
  for (auto it = params.begin(); given && it != params.end(); ++it) {
    if (!it->first.IsScalar()) continue;
    const std::string pname = it->first.Scalar();
    const ParamSpec* ps = spec.find_param(pname);
    if (!ps) {
      std::string msg = who_typed + " has no parameter '" + pname + "'" + did_you_mean(pname, param_names);
      msg += param_names.empty() ? "; it takes no parameters" : "; parameters: " + join(param_names);
      diags.error(it->first.Mark(), msg);
      continue;
    }
    if (overridden.count(pname) || values.count(pname)) continue;
    const YAML::Mark m = value_mark(it->first, it->second);
    places[pname] = {diags.loc(m), ""};
    check_value(*ps, it->second, [&](std::string msg) { diags.error(m, std::move(msg)); });
  }
  for (const auto& [pname, o] : overridden) {
    const auto& loc = o->loc;  // clang 14 (the fuzz build) cannot capture structured bindings
    places[pname] = {loc, " (from --set)"};
    check_value(*spec.find_param(pname), o->value,
                [&](std::string msg) { diags.error(loc, msg + " (from --set)"); });
  }
  for (const auto& ps : spec.params()) {
    if (values.count(ps.name)) continue;
    if (ps.default_value) {
      values[ps.name] = *ps.default_value;
    } else if (!overridden.count(ps.name) && !(given && params[ps.name])) {
      diags.error(key.Mark(), who_typed + " is missing required parameter '" + ps.name + "' (" +
                                  param_expectation(ps) + (ps.doc.empty() ? "" : ": " + ps.doc) + ")");
    }
  }
  return Params(std::move(values));
}

}  // namespace rgbdflow::detail
