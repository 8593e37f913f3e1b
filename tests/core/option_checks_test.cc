// OptionChecks (core/option_checks.h): the shorthand rules' texts, NaN failing
// every rule, all violations kept in order with the first one reported,
// sections prefixing fields, and the two ways a violation becomes an error.
#include "core/option_checks.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "tests/testing/input_error.h"

namespace stowsim {
namespace {

using testing::InputErrorOf;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(OptionChecksTest, KeptRulesRecordNothing) {
  OptionChecks checks;
  EXPECT_TRUE(checks.AtLeast("a", 0, 0));
  EXPECT_TRUE(checks.Above("b", 1e-9, 0));
  EXPECT_TRUE(checks.InRange("c", 1, 0, 1));
  EXPECT_TRUE(checks.RangeWithin("d", {0.1, 0.3}, 0.1, 0.3));
  EXPECT_TRUE(checks.Require(true, "e", 3, "must be odd"));
  EXPECT_TRUE(checks.ok());
  EXPECT_EQ(checks.Message(), "");
  EXPECT_NO_THROW(checks.ThrowInputErrorIfAny("x.yaml"));
  EXPECT_NO_THROW(checks.ThrowInvalidArgumentIfAny("Options"));
}

TEST(OptionChecksTest, ShorthandRulesWriteTheStandardTexts) {
  OptionChecks checks;
  checks.AtLeast("weight", -0.5, 0);
  checks.Above("edge_jump_m", 0, 0);
  checks.InRange("walls.nodes", 100, 4, 64);
  checks.RangeWithin("pod.width", {0.05, 0.2}, 0.1, 0.3);
  checks.InRange("settle.max_steps", 1e6, 1, 100000);
  ASSERT_EQ(checks.violations().size(), 5u);
  EXPECT_EQ(checks.violations()[0].Message(), "weight = -0.5, must be >= 0");
  EXPECT_EQ(checks.violations()[1].Message(), "edge_jump_m = 0, must be > 0");
  EXPECT_EQ(checks.violations()[2].Message(), "walls.nodes = 100, must be in [4, 64]");
  EXPECT_EQ(checks.violations()[3].Message(),
            "pod.width = [0.05, 0.2], must lie within [0.1, 0.3]");
  EXPECT_EQ(checks.violations()[4].Message(), "settle.max_steps = 1e+06, must be in [1, 100000]");
}

TEST(OptionChecksTest, NaNBreaksEveryShorthandRule) {
  OptionChecks checks;
  EXPECT_FALSE(checks.AtLeast("a", kNaN, 0));
  EXPECT_FALSE(checks.Above("b", kNaN, 0));
  EXPECT_FALSE(checks.InRange("c", kNaN, 0, 1));
  EXPECT_FALSE(checks.RangeWithin("d", {kNaN, 0.2}, 0, 1));
  EXPECT_EQ(checks.violations().size(), 4u);
  EXPECT_EQ(checks.Message(), "a = nan, must be >= 0");
}

TEST(OptionChecksTest, ValuesAreWrittenAsAStreamWritesThem) {
  OptionChecks checks;
  checks.Add("int", 1234567, "r");
  checks.Add("double", 0.1 + 0.2, "r");
  checks.Add("string", std::string("\"\""), "r");
  checks.Add("literal", "(missing)", "is required");
  EXPECT_EQ(checks.violations()[0].value, "1234567");
  EXPECT_EQ(checks.violations()[1].value, "0.3");
  EXPECT_EQ(checks.violations()[2].value, "\"\"");
  EXPECT_EQ(checks.violations()[3].Message(), "literal = (missing), is required");
  EXPECT_EQ(NumberText(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(OptionChecksTest, KeepsEveryViolationInOrderAndReportsTheFirst) {
  OptionChecks checks;
  checks.AtLeast("first", -1, 0);
  checks.Require(false, "second", 2, "must be odd");
  ASSERT_EQ(checks.violations().size(), 2u);
  EXPECT_FALSE(checks.ok());
  EXPECT_EQ(checks.violations()[1].field, "second");
  EXPECT_EQ(checks.Message(), "first = -1, must be >= 0");
}

TEST(OptionChecksTest, IncludePutsFieldsUnderASection) {
  OptionChecks inner;
  inner.AtLeast("sigma_base", -0.001, 0);
  OptionChecks outer;
  outer.InRange("camera.width", 8, 16, 4096);
  outer.Include("depth_noise", inner);
  ASSERT_EQ(outer.violations().size(), 2u);
  EXPECT_EQ(outer.violations()[1].Message(), "depth_noise.sigma_base = -0.001, must be >= 0");
}

TEST(OptionChecksTest, AConfigFileViolationIsAnInputErrorNamingTheFile) {
  OptionChecks checks;
  checks.AtLeast("items.count", -3, 1);
  EXPECT_EQ(InputErrorOf([&] { checks.ThrowInputErrorIfAny("scenes/x.yaml"); }),
            "scenes/x.yaml: items.count = -3, must be >= 1");
}

TEST(OptionChecksTest, AFlagViolationNamesTheCommandLine) {
  OptionChecks checks;
  checks.AtLeast("--epochs", 0, 1);
  EXPECT_EQ(InputErrorOf([&] { checks.ThrowInputErrorIfAny(kCommandLine); }),
            "command line: --epochs = 0, must be >= 1");
}

TEST(OptionChecksTest, OptionsFromCodeAreAnInvalidArgument) {
  OptionChecks checks;
  checks.Above("lateral_step", 0, 0);
  try {
    checks.ThrowInvalidArgumentIfAny("AffordanceOptions");
    ADD_FAILURE() << "nothing was thrown";
  } catch (const InputError& e) {
    ADD_FAILURE() << "an InputError: " << e.what();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "AffordanceOptions: lateral_step = 0, must be > 0");
  }
}

}  // namespace
}  // namespace stowsim
