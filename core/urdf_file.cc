#include "core/urdf_file.h"

#include <filesystem>
#include <fstream>
#include <iterator>

#include <urdf_parser/urdf_parser.h>

#include "core/errors.h"

namespace stowsim {

size_t FirstNonUtf8Byte(const std::string& text) {
  const auto byte = [&](size_t i) { return static_cast<unsigned char>(text[i]); };
  size_t i = 0;
  while (i < text.size()) {
    const unsigned char lead = byte(i);
    size_t length = 0;
    unsigned low = 0x80, high = 0xBF;  // the allowed range of the second byte
    if (lead < 0x80) {
      length = 1;
    } else if (lead >= 0xC2 && lead <= 0xDF) {
      length = 2;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
      length = 3;
      if (lead == 0xE0) low = 0xA0;   // no overlong forms
      if (lead == 0xED) high = 0x9F;  // no surrogates
    } else if (lead >= 0xF0 && lead <= 0xF4) {
      length = 4;
      if (lead == 0xF0) low = 0x90;   // no overlong forms
      if (lead == 0xF4) high = 0x8F;  // nothing over U+10FFFF
    } else {
      return i;
    }
    if (i + length > text.size()) return i;
    for (size_t k = 1; k < length; ++k) {
      const unsigned char c = byte(i + k);
      if (c < (k == 1 ? low : 0x80) || c > (k == 1 ? high : 0xBF)) return i;
    }
    i += length;
  }
  return text.size();
}

urdf::ModelInterfaceSharedPtr ReadUrdfFile(const std::string& path) {
  std::error_code error;
  const uintmax_t bytes = std::filesystem::file_size(path, error);
  std::ifstream in(path, std::ios::binary);
  if (error || !in) ThrowInputError(path, "file", "(unreadable)", "must be a readable URDF file");
  if (bytes > kMaxUrdfBytes) {
    ThrowInputError(path, "file", std::to_string(bytes) + " bytes", "a URDF must be at most 1 MiB");
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t bad = FirstNonUtf8Byte(text);
  if (bad < text.size()) {
    ThrowInputError(path, "byte " + std::to_string(bad), "not UTF-8", "a URDF must be UTF-8 text");
  }
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
  if (!model) ThrowInputError(path, "robot", "unparsable", "must be a valid URDF");
  return model;
}

}  // namespace stowsim
