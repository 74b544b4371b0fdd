// Parameters bound to options structs: declared once on a member (type, default and
// limits from the member), validated like any parameter, read back with bind<O>().
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "rgbdflow/graph/registry.hpp"

namespace rgbdflow {
namespace {

enum class Kernel { kHuber, kTukey, kNone };

struct SolverOptions {
  bool robust = true;
  int iterations = 10;
  std::uint8_t levels = 3;
  std::uint64_t seed = 42;
  float gate_m = 0.25F;
  double tolerance = 1e-6;
  std::string name = "icp";
  std::vector<double> weights{1.0, 0.5};
  std::vector<int> per_level{4, 6, 10};
  Kernel kernel = Kernel::kTukey;
  double not_a_parameter = 7.0;
};

struct OutputOptions {
  std::string path = "out/x.ply";
};

class Bound : public Node {
 public:
  static void describe(NodeSpec& s) {
    s.param(&SolverOptions::robust, "robust", "robust");
    s.param(&SolverOptions::iterations, "iterations", "iterations").range(1, 100);
    s.param(&SolverOptions::levels, "levels", "pyramid levels");
    s.param(&SolverOptions::seed, "seed", "random seed");
    s.param(&SolverOptions::gate_m, "gate_m", "gate").unit("m");
    s.param(&SolverOptions::tolerance, "tolerance", "tolerance");
    s.param(&SolverOptions::name, "name", "name");
    s.param(&SolverOptions::weights, "weights", "weights");
    s.param(&SolverOptions::per_level, "per_level", "iterations per level").min(1);
    s.param(&SolverOptions::kernel, "kernel",
            {{"huber", Kernel::kHuber}, {"tukey", Kernel::kTukey}, {"none", Kernel::kNone}}, "kernel");
    s.param(&OutputOptions::path, "path", "output file");
  }
  explicit Bound(const NodeConfig& c)
      : solver(c.params.bind<SolverOptions>()), out(c.params.bind<OutputOptions>()) {}
  void process(Context& /*ctx*/) override {}
  SolverOptions solver;
  OutputOptions out;
};

NodeSpec spec_of_bound() {
  NodeSpec s;
  Bound::describe(s);
  return s;
}

/// The parameters a loader would hand over: every default, then `overrides`.
Params defaults_with(const NodeSpec& spec, const std::map<std::string, ParamValue>& overrides) {
  std::map<std::string, ParamValue> values;
  for (const auto& p : spec.params()) values[p.name] = *p.default_value;
  for (const auto& [k, v] : overrides) values[k] = v;
  return Params(values);
}

TEST(BoundParams, TypesDefaultsAndLimitsComeFromTheMember) {
  const NodeSpec s = spec_of_bound();
  EXPECT_EQ(s.find_param("robust")->type, ParamType::kBool);
  EXPECT_EQ(std::get<std::int64_t>(*s.find_param("iterations")->default_value), 10);
  EXPECT_EQ(s.find_param("iterations")->int_max, std::numeric_limits<int>::max());
  EXPECT_EQ(s.find_param("levels")->int_min, 0);
  EXPECT_EQ(s.find_param("levels")->int_max, 255);
  EXPECT_EQ(s.find_param("seed")->int_min, 0);
  EXPECT_EQ(s.find_param("gate_m")->type, ParamType::kDouble);
  EXPECT_DOUBLE_EQ(std::get<double>(*s.find_param("gate_m")->default_value), 0.25);
  EXPECT_EQ(s.find_param("gate_m")->unit, "m");
  EXPECT_EQ(std::get<std::string>(*s.find_param("name")->default_value), "icp");
  EXPECT_EQ(std::get<std::vector<double>>(*s.find_param("per_level")->default_value),
            (std::vector<double>{4, 6, 10}));
  EXPECT_EQ(std::get<std::string>(*s.find_param("kernel")->default_value), "tukey");
  EXPECT_EQ(s.find_param("kernel")->choices, (std::vector<std::string>{"huber", "tukey", "none"}));
  EXPECT_EQ(s.find_param("not_a_parameter"), nullptr);
}

TEST(BoundParams, ValuesOutsideTheMembersTypeAreRefusedWithWhatWasExpected) {
  const NodeSpec s = spec_of_bound();
  EXPECT_NE(s.find_param("levels")->check(std::int64_t{256}).find("[0, 255]"), std::string::npos);
  EXPECT_EQ(s.find_param("levels")->check(std::int64_t{255}), "");
  EXPECT_NE(s.find_param("seed")->check(std::int64_t{-1}), "");
  EXPECT_NE(s.find_param("per_level")->check(std::vector<double>{4, 2.5}).find("a list of integers"),
            std::string::npos);
  EXPECT_NE(s.find_param("per_level")->check(std::vector<double>{4, 0}).find("every element"),
            std::string::npos);
  EXPECT_EQ(s.find_param("per_level")->check(std::vector<double>{1, 2}), "");
  EXPECT_NE(s.find_param("kernel")->check(std::string("cauchy")).find("'huber'"), std::string::npos);
}

TEST(BoundParams, ConstructionBindsTheInstancesValues) {
  Registry r;
  r.add_node<Bound>("bound");
  const NodeType* t = r.find("bound");
  ASSERT_NE(t, nullptr);
  NodeConfig c;
  c.params = defaults_with(t->spec, {{"iterations", std::int64_t{33}},
                                     {"levels", std::int64_t{5}},
                                     {"seed", std::int64_t{1} << 40},
                                     {"gate_m", 0.5},
                                     {"robust", false},
                                     {"name", std::string("gicp")},
                                     {"per_level", std::vector<double>{7, 8}},
                                     {"kernel", std::string("none")},
                                     {"path", std::string("a.ply")}});
  const auto node = t->create(c);
  const auto& b = dynamic_cast<const Bound&>(*node);
  EXPECT_EQ(b.solver.iterations, 33);
  EXPECT_EQ(b.solver.levels, 5);
  EXPECT_EQ(b.solver.seed, std::uint64_t{1} << 40);
  EXPECT_FLOAT_EQ(b.solver.gate_m, 0.5F);
  EXPECT_FALSE(b.solver.robust);
  EXPECT_EQ(b.solver.name, "gicp");
  EXPECT_EQ(b.solver.per_level, (std::vector<int>{7, 8}));
  EXPECT_EQ(b.solver.weights, (std::vector<double>{1.0, 0.5}));
  EXPECT_EQ(b.solver.kernel, Kernel::kNone);
  EXPECT_DOUBLE_EQ(b.solver.not_a_parameter, 7.0);
  EXPECT_EQ(b.out.path, "a.ply");
}

TEST(BoundParams, StaticChecksSeeBoundValues) {
  NodeSpec s = spec_of_bound();
  s.check([](const NodeConfig& c, ParamErrors& e) {
    if (c.params.bind<SolverOptions>().kernel == Kernel::kNone) e.error("kernel", "none is not allowed here");
  });
  NodeConfig c;
  c.params = defaults_with(s, {{"kernel", std::string("none")}});
  const ParamErrors errors = s.check_params(c);
  ASSERT_EQ(errors.list().size(), 1u);
  EXPECT_EQ(errors.list()[0].param, "kernel");
  c.params = defaults_with(s, {});
  EXPECT_TRUE(s.check_params(c).empty());
}

TEST(BoundParams, BindingAStructWithNoDeclaredParameterIsAProgrammingError) {
  const NodeSpec s = spec_of_bound();
  Params p = defaults_with(s, {});
  p.attach(s.bindings());
  struct Unrelated {
    int x = 0;
  };
  EXPECT_THROW(static_cast<void>(p.bind<Unrelated>()), std::logic_error);
  EXPECT_EQ(p.bind<OutputOptions>().path, "out/x.ply");
}

TEST(BoundParams, ARequiredMemberHasNoDefault) {
  NodeSpec s;
  s.required_param(&OutputOptions::path, "path", "output file");
  ASSERT_NE(s.find_param("path"), nullptr);
  EXPECT_EQ(s.find_param("path")->type, ParamType::kString);
  EXPECT_FALSE(s.find_param("path")->default_value.has_value());
  Params p({{"path", std::string("b.ply")}});
  p.attach(s.bindings());
  EXPECT_EQ(p.bind<OutputOptions>().path, "b.ply");
}

TEST(BoundParams, AnEnumDefaultWithoutANameIsRefusedAtDeclaration) {
  NodeSpec s;
  EXPECT_THROW(s.param(&SolverOptions::kernel, "kernel", {{"huber", Kernel::kHuber}}, "kernel"),
               std::logic_error);
}

}  // namespace
}  // namespace rgbdflow
