// ConfigNode, the validating YAML reader: every refusal is the one-line
// "<file>: <field> = <value>, <rule>" with the field's dotted path.

#include "core/config_reader.h"

#include <gtest/gtest.h>

#include "tests/testing/input_error.h"

namespace stowsim {
namespace {

using testing::InputErrorOf;

constexpr char kYaml[] = R"(
items:
  count: 3
  families:
    - {name: box, size: [0.1, 0.2]}
    - {name: book, size: [0.3, 0.1]}
camera:
  fov: 1.2
  name: front
  flip: yes
  position: [0.1, 0.2]
)";

ConfigNode Doc() { return ConfigNode::LoadString(kYaml, "x.yaml"); }

TEST(ConfigReaderTest, ReadsValuesAndFallsBackOnlyForMissingKeys) {
  const ConfigNode doc = Doc();
  const ConfigNode items = doc.Child("items");
  EXPECT_EQ(items.Int("count"), 3);
  EXPECT_EQ(items.Int("missing", 7), 7);
  EXPECT_DOUBLE_EQ(doc.Child("camera").Double("fov", 9.0), 1.2);
  EXPECT_EQ(doc.Child("camera").String("name"), "front");
  const ConfigNode families = items.Child("families");
  ASSERT_TRUE(families.IsSequence());
  ASSERT_EQ(families.size(), 2u);
  EXPECT_EQ(families[1].String("name"), "book");
  EXPECT_FALSE(doc.Child("absent", /*required=*/false).IsDefined());
}

TEST(ConfigReaderTest, NamesTheDottedPathOfABadValue) {
  const ConfigNode families = Doc().Child("items").Child("families");
  EXPECT_EQ(InputErrorOf([&] { families[1].Range("size"); }),
            "x.yaml: items.families[1].size = [0.3, 0.1], min must be <= max");
  EXPECT_EQ(InputErrorOf([&] { families[0].Double("name"); }),
            "x.yaml: items.families[0].name = box, must be a number");
  EXPECT_EQ(InputErrorOf([&] { Doc().Child("items").Int("nothing"); }),
            "x.yaml: items.nothing = (missing), is required");
}

TEST(ConfigReaderTest, RefusesUnknownKeysNamingTheKnownOnes) {
  const std::string message = InputErrorOf([] {
    Doc().Child("camera").RequireKnownKeys({"fov", "name", "flip"});
  });
  EXPECT_EQ(message.rfind("x.yaml: camera.position = [0.1, 0.2], unknown field (known: ", 0), 0u)
      << message;
}

TEST(ConfigReaderTest, RangeRulesSayTheirBounds) {
  const ConfigNode camera = Doc().Child("camera");
  EXPECT_EQ(InputErrorOf([&] { camera.RequireMin("fov", -1, 0); }),
            "x.yaml: camera.fov = -1, must be >= 0");
  EXPECT_EQ(InputErrorOf([&] { camera.RequireInRange("fov", 2, 0, 1); }),
            "x.yaml: camera.fov = 2, must be in [0, 1]");
  EXPECT_EQ(InputErrorOf([&] { camera.Numbers("position", 3, "[x, y, z]"); }),
            "x.yaml: camera.position = [0.1, 0.2], must be [x, y, z]");
  EXPECT_NO_THROW(camera.RequireInRange("fov", 0.5, 0, 1));
}

TEST(ConfigReaderTest, RefusesTextThatIsNotYamlWithItsLine) {
  const std::string message =
      InputErrorOf([] { ConfigNode::LoadString("a: [1, 2\nb: 3\n", "bad.yaml"); });
  EXPECT_EQ(message.rfind("bad.yaml: line ", 0), 0u) << message;
  EXPECT_NE(message.find("invalid YAML"), std::string::npos) << message;
  EXPECT_EQ(InputErrorOf([] { ConfigNode::LoadFile("/nonexistent/x.yaml"); }),
            "/nonexistent/x.yaml: file = unreadable, must exist and be readable");
}

}  // namespace
}  // namespace stowsim
