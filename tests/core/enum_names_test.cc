// Enum names from one table (core/enum_names.h): Name, TryParse and Parse on a
// table declared here as an enum's own header declares it, and the one refusal.
#include "core/enum_names.h"

#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "tests/testing/input_error.h"

namespace stowsim {
namespace test_enum {

enum class Fruit { kApple = 0, kPear = 1, kQuince = 2, kUnnamed = 3 };
inline constexpr EnumName<Fruit> kFruitNames[] = {
    {Fruit::kApple, "Apple"}, {Fruit::kPear, "Pear"}, {Fruit::kQuince, "Quince"}};
constexpr const auto& EnumNames(Fruit) { return kFruitNames; }

}  // namespace test_enum

namespace {

using test_enum::Fruit;
using testing::InputErrorOf;

TEST(EnumNamesTest, NameIsTheTablesSpelling) {
  EXPECT_STREQ(Name(Fruit::kApple), "Apple");
  EXPECT_STREQ(Name(Fruit::kQuince), "Quince");
}

TEST(EnumNamesTest, AValueTheTableLacksIsNamedQuestionMark) {
  EXPECT_STREQ(Name(Fruit::kUnnamed), "?");
}

TEST(EnumNamesTest, EveryNameParsesBackToItsValue) {
  for (const EnumName<Fruit>& e : test_enum::kFruitNames) {
    EXPECT_EQ(TryParse<Fruit>(e.name), e.value);
    EXPECT_EQ(Parse<Fruit>(e.name, "f", "x"), e.value);
  }
}

TEST(EnumNamesTest, ExactMatchIsTheDefault) {
  EXPECT_EQ(TryParse<Fruit>("pear"), std::nullopt);
  EXPECT_EQ(TryParse<Fruit>("Pear "), std::nullopt);
  EXPECT_EQ(TryParse<Fruit>(""), std::nullopt);
}

TEST(EnumNamesTest, AnyCaseMatchesEveryCase) {
  EXPECT_EQ(TryParse<Fruit>("pear", NameCase::kAny), Fruit::kPear);
  EXPECT_EQ(TryParse<Fruit>("QUINCE", NameCase::kAny), Fruit::kQuince);
  EXPECT_EQ(TryParse<Fruit>("fig", NameCase::kAny), std::nullopt);
}

TEST(EnumNamesTest, NameListIsTableOrder) {
  EXPECT_EQ(NameList<Fruit>(), "Apple, Pear, Quince");
  EXPECT_EQ(NameList<Fruit>(NameCase::kAny), "apple, pear, quince");
  EXPECT_EQ(NameList<Fruit>(NameCase::kExact, ","), "Apple,Pear,Quince");
  EXPECT_EQ(OneOfRule<Fruit>(), "must be one of Apple, Pear, Quince");
}

TEST(EnumNamesTest, ParseRefusesWithTheOneMessage) {
  EXPECT_EQ(InputErrorOf([] { Parse<Fruit>("Fig", "basket.yaml", "fruit"); }),
            "basket.yaml: fruit = Fig, must be one of Apple, Pear, Quince");
  EXPECT_EQ(InputErrorOf([] { Parse<Fruit>("fig", "command line", "--fruit", NameCase::kAny); }),
            "command line: --fruit = fig, must be one of apple, pear, quince");
}

TEST(EnumNamesTest, AnEmptyTextShowsAsQuotes) {
  EXPECT_EQ(InputErrorOf([] { Parse<Fruit>("", "basket.yaml", "fruit"); }),
            "basket.yaml: fruit = \"\", must be one of Apple, Pear, Quince");
}

}  // namespace
}  // namespace stowsim
