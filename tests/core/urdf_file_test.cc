// The URDF reader (core/urdf_file.h): the shipped files parse, and files
// urdfdom's TinyXML should not see (invalid UTF-8, oversized) are refused by
// name before it reads them.
#include "core/urdf_file.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"

namespace stowsim {
namespace {

namespace fs = std::filesystem;

std::string Scratch(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "stowsim_urdf_file_test";
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string Refusal(const std::string& path) {
  try {
    ReadUrdfFile(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(read)";
}

TEST(UrdfFileTest, TheShippedBladeAndPodParse) {
  for (const char* name : {"blade", "pod"}) {
    const urdf::ModelInterfaceSharedPtr model =
        ReadUrdfFile(std::string(STOWSIM_SOURCE_ROOT) + "/assets/" + name + ".urdf");
    ASSERT_TRUE(model) << name;
    EXPECT_FALSE(model->getName().empty()) << name;
  }
}

TEST(UrdfFileTest, FindsTheFirstByteThatIsNotUtf8) {
  EXPECT_EQ(FirstNonUtf8Byte("plain <robot/>"), 14u);
  EXPECT_EQ(FirstNonUtf8Byte("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"), 14u);  // é € 😀
  EXPECT_EQ(FirstNonUtf8Byte("ab\xebz"), 2u);             // a 3-byte lead without its tail
  EXPECT_EQ(FirstNonUtf8Byte("ab\xe2\x82"), 2u);          // cut at the end
  EXPECT_EQ(FirstNonUtf8Byte("\xc0\xaf"), 0u);            // overlong '/'
  EXPECT_EQ(FirstNonUtf8Byte("x\xed\xa0\x80"), 1u);       // a surrogate
  EXPECT_EQ(FirstNonUtf8Byte("xy\xf4\x90\x80\x80"), 2u);  // over U+10FFFF
  EXPECT_EQ(FirstNonUtf8Byte("\x80"), 0u);                // a lone continuation byte
}

TEST(UrdfFileTest, InvalidUtf8IsRefusedBeforeUrdfdomReadsIt) {
  // What the urdf fuzz target found: 0xEB bytes (3-byte UTF-8 leads) inside a
  // tag name near the end of the file made TinyXML 2.6.2 read past its buffer.
  const std::string path = Scratch("bad_utf8.urdf",
                                   "<robot name=\"x\">\n \xeb\xeb\xeb\xeb <m\xeb\xeb\xeb"
                                   "at\xeb");
  EXPECT_EQ(Refusal(path), path + ": byte 18 = not UTF-8, a URDF must be UTF-8 text");
}

TEST(UrdfFileTest, OtherBadFilesAreRefusedNamingTheFile) {
  EXPECT_EQ(Refusal("/nonexistent/x.urdf"),
            "/nonexistent/x.urdf: file = (unreadable), must be a readable URDF file");
  const std::string text = Scratch("not_urdf.urdf", "<html></html>");
  EXPECT_EQ(Refusal(text), text + ": robot = unparsable, must be a valid URDF");
  const std::string big = Scratch("big.urdf", std::string(kMaxUrdfBytes + 1, ' '));
  EXPECT_EQ(Refusal(big), big + ": file = 1048577 bytes, a URDF must be at most 1 MiB");
}

}  // namespace
}  // namespace stowsim
