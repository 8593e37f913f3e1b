#pragma once
/// @file The names of an enum's values, and parsing them back, from one table
/// beside the enum.
///
/// An enum with names declares its table of {value, "name"} pairs and the hook
/// that finds it (by argument-dependent lookup), in the enum's own namespace:
///
///   enum class WallFace { kLeft = 0, kRight = 1, kTop = 2, kBottom = 3, kBack = 4 };
///   inline constexpr EnumName<WallFace> kWallFaceNames[] = {
///       {WallFace::kLeft, "left"}, {WallFace::kRight, "right"}, ...};
///   constexpr const auto& EnumNames(WallFace) { return kWallFaceNames; }
///
/// Everything else comes from the table: Name(WallFace::kTop) is "top";
/// TryParse<WallFace>("top") is WallFace::kTop; Parse<WallFace>(text, file,
/// field) refuses anything else with the one message (STYLE.md §4)
///
///   "<file>: <field> = <text>, must be one of left, right, top, bottom, back"
///
/// so a caller supplies only where the text came from. The table's order is
/// the order the names are listed in.

#include <cctype>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include "core/errors.h"

namespace stowsim {

/// One row of an enum's name table.
template <typename E>
struct EnumName {
  E value;
  const char* name;
};

/// How parsing compares text with the names.
enum class NameCase {
  kExact,  ///< exactly the table's spelling
  /// Any case ("wall", "Wall"); refusals then list the names in lower case,
  /// the spelling the command line and Python document.
  kAny,
};

namespace core::internal {

inline std::string Lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace core::internal

/// The name of `value` in its enum's table; "?" for a value the table lacks
/// (a value cast from an unchecked integer).
template <typename E, typename = std::enable_if_t<std::is_enum_v<E>>>
const char* Name(E value) {
  for (const EnumName<E>& e : EnumNames(E{})) {
    if (e.value == value) return e.name;
  }
  return "?";
}

/// Name(value) in lower case: the spelling of the command line, Python and
/// stored keys ("direct" for Strategy::kDirect).
template <typename E, typename = std::enable_if_t<std::is_enum_v<E>>>
std::string LowerName(E value) {
  return core::internal::Lower(Name(value));
}

/// The value named `text`; nullopt for a name the table lacks.
template <typename E>
std::optional<E> TryParse(std::string_view text, NameCase match = NameCase::kExact) {
  const std::string lower = match == NameCase::kAny ? core::internal::Lower(text) : std::string();
  for (const EnumName<E>& e : EnumNames(E{})) {
    if (match == NameCase::kExact ? text == e.name : lower == core::internal::Lower(e.name)) {
      return e.value;
    }
  }
  return std::nullopt;
}

/// "a, b, c": the table's names in table order, joined by `separator` (in lower
/// case for NameCase::kAny). For messages, --help texts and stored name lists.
template <typename E>
std::string NameList(NameCase match = NameCase::kExact, std::string_view separator = ", ") {
  std::string out;
  bool first = true;
  for (const EnumName<E>& e : EnumNames(E{})) {
    if (!first) out += separator;
    first = false;
    out += match == NameCase::kAny ? core::internal::Lower(e.name) : e.name;
  }
  return out;
}

/// The rule of a refusal: "must be one of a, b, c".
template <typename E>
std::string OneOfRule(NameCase match = NameCase::kExact) {
  return "must be one of " + NameList<E>(match);
}

/// The value named `text`. Throws InputError "<file>: <field> = <text>, must
/// be one of a, b, c" for anything else (an empty text shows as "").
template <typename E>
E Parse(const std::string& text, const std::string& file, const std::string& field,
        NameCase match = NameCase::kExact) {
  if (const std::optional<E> value = TryParse<E>(text, match)) return *value;
  ThrowInputError(file, field, text.empty() ? "\"\"" : text, OneOfRule<E>(match));
}

}  // namespace stowsim
