// NodeSpec: ports, parameters and traits of a node type.
#include <filesystem>
#include <limits>

#include "rgbdflow/graph/node.hpp"

namespace rgbdflow {

ParamSpec& ParamBuilder::p() { return spec_.params_[index_]; }
ParamBuilder& ParamBuilder::range(double lo, double hi) {
  p().min = lo;
  p().max = hi;
  return *this;
}
ParamBuilder& ParamBuilder::min(double lo) {
  p().min = lo;
  return *this;
}
ParamBuilder& ParamBuilder::max(double hi) {
  p().max = hi;
  return *this;
}
ParamBuilder& ParamBuilder::unit(std::string u) {
  p().unit = std::move(u);
  return *this;
}
ParamBuilder& ParamBuilder::choices(std::vector<std::string> c) {
  p().choices = std::move(c);
  return *this;
}
ParamBuilder& ParamBuilder::integer_list() {
  p().integer_list = true;
  return *this;
}

void NodeSpec::add_binding(std::type_index owner, const std::string& name,
                           std::function<void(const Params&, void*)> assign) {
  // Redeclaring a name replaces its binding, as add_param replaces its spec.
  std::erase_if(*bindings_, [&](const ParamBinding& b) { return b.name == name; });
  bindings_->push_back({owner, name, std::move(assign)});
}

ParamBuilder NodeSpec::int_param(const std::string& name, std::int64_t def, std::int64_t lo, std::int64_t hi,
                                 std::string doc) {
  ParamSpec p;
  p.name = name;
  p.type = ParamType::kInt;
  p.default_value = def;
  p.doc = std::move(doc);
  p.int_min = lo;
  p.int_max = hi;
  return add_param(std::move(p));
}

ParamBuilder NodeSpec::add_param(ParamSpec p) {
  for (auto& existing : params_) {
    if (existing.name == p.name) {
      existing = std::move(p);
      return {*this, static_cast<std::size_t>(&existing - params_.data())};
    }
  }
  params_.push_back(std::move(p));
  return {*this, params_.size() - 1};
}

namespace {
ParamSpec make(const std::string& name, ParamType type, std::optional<ParamValue> def, std::string doc) {
  ParamSpec p;
  p.name = name;
  p.type = type;
  p.default_value = std::move(def);
  p.doc = std::move(doc);
  return p;
}
}  // namespace

ParamBuilder NodeSpec::param(const std::string& name, bool def, std::string doc) {
  return add_param(make(name, ParamType::kBool, def, std::move(doc)));
}
ParamBuilder NodeSpec::param(const std::string& name, int def, std::string doc) {
  ParamSpec p = make(name, ParamType::kInt, std::int64_t{def}, std::move(doc));
  p.int_min = std::numeric_limits<int>::min();  // read back as an int: must fit one
  p.int_max = std::numeric_limits<int>::max();
  return add_param(std::move(p));
}
ParamBuilder NodeSpec::param(const std::string& name, std::int64_t def, std::string doc) {
  return add_param(make(name, ParamType::kInt, def, std::move(doc)));
}
ParamBuilder NodeSpec::param(const std::string& name, double def, std::string doc) {
  return add_param(make(name, ParamType::kDouble, def, std::move(doc)));
}
ParamBuilder NodeSpec::param(const std::string& name, const char* def, std::string doc) {
  return add_param(make(name, ParamType::kString, std::string(def), std::move(doc)));
}
ParamBuilder NodeSpec::param(const std::string& name, std::string def, std::string doc) {
  return add_param(make(name, ParamType::kString, std::move(def), std::move(doc)));
}
ParamBuilder NodeSpec::param(const std::string& name, std::vector<double> def, std::string doc) {
  return add_param(make(name, ParamType::kDoubleList, std::move(def), std::move(doc)));
}
ParamBuilder NodeSpec::required_param(const std::string& name, ParamType type, std::string doc) {
  return add_param(make(name, type, std::nullopt, std::move(doc)));
}

std::vector<std::string> NodeSpec::fill_defaults(std::map<std::string, ParamValue>& values) const {
  std::vector<std::string> missing;
  for (const auto& p : params_) {
    if (values.count(p.name)) continue;
    if (p.default_value) {
      values[p.name] = *p.default_value;
    } else {
      missing.push_back(p.name);
    }
  }
  return missing;
}

bool NodeSpec::holds_outputs() const {
  for (const auto& p : outputs_)
    if (p.emits == Emits::kLater) return true;
  return false;
}

const PortSpec* NodeSpec::find_input(std::string_view name) const {
  for (const auto& p : inputs_)
    if (p.name == name) return &p;
  return nullptr;
}
const PortSpec* NodeSpec::find_output(std::string_view name) const {
  for (const auto& p : outputs_)
    if (p.name == name) return &p;
  return nullptr;
}
const ParamSpec* NodeSpec::find_param(std::string_view name) const {
  for (const auto& p : params_)
    if (p.name == name) return &p;
  return nullptr;
}
int NodeSpec::input_index(const PortDecl* decl) const {
  for (std::size_t i = 0; i < inputs_.size(); ++i)
    if (inputs_[i].decl == decl) return static_cast<int>(i);
  return -1;
}
int NodeSpec::output_index(const PortDecl* decl) const {
  for (std::size_t i = 0; i < outputs_.size(); ++i)
    if (outputs_[i].decl == decl) return static_cast<int>(i);
  return -1;
}

ParamErrors NodeSpec::check_params(const NodeConfig& config) const {
  ParamErrors errors;
  if (checks_.empty()) return errors;
  NodeConfig bound = config;
  bound.params.attach(bindings_);
  for (const auto& fn : checks_) {
    try {
      fn(bound, errors);
    } catch (const std::exception& e) {
      errors.error("", std::string("parameter check failed: ") + e.what());
    }
  }
  return errors;
}

bool NodeConfig::connected(const PortDecl& input) const {
  for (const auto& name : connected_inputs)
    if (name == input.name) return true;
  return false;
}

std::string NodeConfig::output_path(const std::string& path) const {
  namespace fs = std::filesystem;
  if (path.empty() || fs::path(path).is_absolute() || output_dir.empty() || output_dir == ".") return path;
  return (fs::path(output_dir) / path).string();
}

}  // namespace rgbdflow
