#include "params/catalog.h"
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
