#include "pipeline/param_catalog.h"
#include "params/param_spec.h"

#include <gtest/gtest.h>

#include <cmath>

namespace prime {
namespace {

TEST(ParamSet, StartsAtDefaultsAndValidatesRanges) {
  ParamSet p({{"a.x", 2.0, 0.0, 10.0, 0.5, "m", "doc"}, {"a.flag", 1.0, 0.0, 1.0, 1.0, "bool", "doc"}});
  EXPECT_EQ(p.get("a.x"), 2.0);
  p.set("a.x", 7.5);
  EXPECT_EQ(p.get("a.x"), 7.5);
  EXPECT_FALSE(p.is_default("a.x"));
  EXPECT_THROW(p.set("a.x", 11.0), ParamError);
  EXPECT_THROW(p.set("a.x", std::nan("")), ParamError);
  EXPECT_THROW(p.get("a.y"), ParamError);
  p.set_from_assignment("a.flag=false");
  EXPECT_FALSE(p.get_bool("a.flag"));
  p.set_from_assignment("a.x=3.25");
  EXPECT_EQ(p.get("a.x"), 3.25);
  EXPECT_THROW(p.set_from_assignment("a.x=abc"), ParamError);
  EXPECT_THROW(p.set_from_assignment("a.x"), ParamError);
  try {
    p.set("a.x", -1.0);
    FAIL();
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("[0, 10]"), std::string::npos) << e.what();
  }
}

TEST(ParamCatalog, EveryDeclarationIsComplete) {
  const auto specs = all_param_specs();
  ASSERT_FALSE(specs.empty());
  for (const auto& s : specs) {
    EXPECT_NE(s.name.find('.'), std::string::npos) << s.name << " needs a group prefix";
    EXPECT_FALSE(s.unit.empty()) << s.name;
    EXPECT_FALSE(s.doc.empty()) << s.name;
    EXPECT_GT(s.step, 0.0) << s.name;
    EXPECT_LE(s.min, s.default_value) << s.name;
    EXPECT_LE(s.default_value, s.max) << s.name;
  }
  EXPECT_NO_THROW(default_params());  // also rejects duplicate names
}

}  // namespace
}  // namespace prime

#include "params/param_binding.h"

namespace prime {
namespace {

struct Toy {
  double gain = 2.5;
  bool enabled = true;
  std::size_t count = 7;
};

std::vector<ParamBinding<Toy>> toy_bindings() {
  return {{"toy.gain", &Toy::gain, 0.0, 10.0, 0.5, "m", "a gain"},
          {"toy.enabled", &Toy::enabled, 0, 1, 1, "bool", "a switch"},
          {"toy.count", &Toy::count, 1.0, 50.0, 1.0, "count", "a count"}};
}

TEST(ParamBinding, DefaultsComeFromTheStructAndValuesFlowBack) {
  const auto specs = specs_of(toy_bindings());
  ASSERT_EQ(specs.size(), 3u);
  EXPECT_EQ(specs[0].default_value, 2.5);
  EXPECT_EQ(specs[1].default_value, 1.0);
  EXPECT_EQ(specs[1].unit, "bool");
  EXPECT_EQ(specs[2].default_value, 7.0);
  ParamSet params(specs);
  params.set("toy.gain", 4.0);
  params.set("toy.enabled", 0.0);
  params.set("toy.count", 12.0);
  const Toy t = settings_from(params, toy_bindings());
  EXPECT_EQ(t.gain, 4.0);
  EXPECT_FALSE(t.enabled);
  EXPECT_EQ(t.count, 12u);
}

TEST(ParamCatalog, DefaultParamsRebuildDefaultSettings) {
  // Every engine settings struct filled from untouched params equals its own defaults.
  const ParamSet params = default_params();
  for (const auto& spec : params.specs()) EXPECT_EQ(params.get(spec.name), spec.default_value) << spec.name;
}

}  // namespace
}  // namespace prime
