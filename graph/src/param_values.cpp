// Parameter values from the graph file and `--set` overrides, checked against the
// node type's declarations (see semantic.hpp).
#include "semantic.hpp"

#include <algorithm>

namespace rgbdflow::detail {

namespace {

// What `spec` expects, in the words of ParamSpec::check().
std::string param_expectation(const ParamSpec& spec) {
  const ParamValue wrong = spec.type == ParamType::kBool ? ParamValue(std::string()) : ParamValue(false);
  std::string e = spec.check(wrong);
  return e.empty() ? std::string("a value of type ") + param_type_name(spec.type) : e;
}

// The value at `path` -> ParamValue as written (ParamSpec::accept converts an int for
// a double); nullopt (with `got`) when it cannot be one the spec's type accepts.
std::optional<ParamValue> to_param_value(const ParamSpec& spec, const Document& doc, const Path& path,
                                         std::string& got) {
  got = doc.describe(path);
  const json& v = *doc.at(path);
  switch (v.type()) {
    case json::value_t::boolean:
      return ParamValue(v.get<bool>());
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return ParamValue(v.get<std::int64_t>());
    case json::value_t::number_float:
      return ParamValue(v.get<double>());
    case json::value_t::string:
      return ParamValue(v.get<std::string>());
    case json::value_t::array:
      break;
    default:
      return std::nullopt;
  }
  if (spec.type != ParamType::kDoubleList) return std::nullopt;
  std::vector<double> list;
  Path item = path;
  item.emplace_back();
  for (std::size_t i = 0; i < v.size(); ++i) {
    item.back() = std::to_string(i);
    if (!v[i].is_number()) {
      got = "a list containing " + doc.describe(item);
      return std::nullopt;
    }
    list.push_back(v[i].get<double>());
  }
  return ParamValue(std::move(list));
}

}  // namespace

Params bind_params(const NodeSpec& spec, const std::string& name, const std::string& type,
                   const YAML::Mark& key, const Document& doc, const Path& params,
                   std::vector<Override>* overrides, Diagnostics& diags, ParamPlaces& places) {
  const std::string who = "node '" + name + "'";
  const std::string who_typed = who + " (type " + type + ")";
  std::map<std::string, ParamValue> values;
  std::vector<std::string> param_names;
  for (const auto& p : spec.params()) param_names.push_back(p.name);
  auto check_value = [&](const ParamSpec& ps, const Document& d, const Path& p, auto&& report) {
    std::string got;
    auto value = to_param_value(ps, d, p, got);
    std::string expected = value ? ps.accept(*value) : param_expectation(ps);
    if (!value || (!expected.empty() && param_value_type(*value) != ps.type)) {
      report(who + " parameter '" + ps.name + "': expected " + expected + ", got " + got);
    } else if (!expected.empty()) {
      report(who + " parameter '" + ps.name + "' is " + param_value_str(*value) + ", expected " + expected);
    } else {
      values[ps.name] = std::move(*value);
    }
  };
  auto unknown = [&](const std::string& pname) {
    return who_typed + " has no parameter '" + pname + "'" + did_you_mean(pname, param_names) +
           (param_names.empty() ? "; it takes no parameters" : "; parameters: " + join(param_names));
  };
  std::map<std::string, Override*> overridden;
  for (std::size_t i = 0; overrides && i < overrides->size(); ++i) {
    Override& o = (*overrides)[i];
    if (spec.find_param(o.param)) {
      overridden[o.param] = &o;  // the last override of a name wins
    } else {
      diags.error(o.loc, unknown(o.param));
    }
  }
  const std::vector<std::string>& given = doc.keys(params);
  Path path = params;
  path.emplace_back();
  for (const auto& pname : given) {
    path.back() = pname;
    const ParamSpec* ps = spec.find_param(pname);
    if (!ps) {
      diags.error(doc.mark(path), unknown(pname));
      continue;
    }
    if (overridden.count(pname)) continue;
    const YAML::Mark m = doc.mark(path, false);
    places[pname] = {diags.loc(m), ""};
    check_value(*ps, doc, path, [&](std::string msg) { diags.error(m, std::move(msg)); });
  }
  for (const auto& [pname, o] : overridden) {
    const auto& loc = o->loc;  // clang 14 (the fuzz build) cannot capture structured bindings
    places[pname] = {loc, " (from --set)"};
    check_value(*spec.find_param(pname), o->value, {},
                [&](std::string msg) { diags.error(loc, msg + " (from --set)"); });
  }
  for (const auto& pname : spec.fill_defaults(values)) {
    if (overridden.count(pname) || std::count(given.begin(), given.end(), pname))
      continue;  // given, but not valid
    const ParamSpec& ps = *spec.find_param(pname);
    diags.error(key, who_typed + " is missing required parameter '" + pname + "' (" + param_expectation(ps) +
                         (ps.doc.empty() ? "" : ": " + ps.doc) + ")");
  }
  return Params(std::move(values));
}

}  // namespace rgbdflow::detail
