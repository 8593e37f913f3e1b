#pragma once
/// @file A validating reader over a YAML document.
///
/// Every accessor names the field by its dotted path ("items.families[2].size.x"),
/// so a bad value produces the standard one-line InputError
/// "<file>: <field> = <value>, <rule>". Unknown keys are refused too, which
/// catches typos that would otherwise silently fall back to a default.

#include <array>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace stowsim {

class ConfigNode {
 public:
  /// Parses `path`; throws InputError if it cannot be read or is not YAML.
  static ConfigNode LoadFile(const std::string& path);
  /// Parses YAML text; `file` is only used in messages.
  static ConfigNode LoadString(const std::string& text, const std::string& file);

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  bool Has(const std::string& key) const;

  /// The child map/sequence `key`; throws if missing and `required`, else returns
  /// an undefined node (IsDefined() == false).
  ConfigNode Child(const std::string& key, bool required = true) const;
  bool IsDefined() const { return node_.IsDefined() && !node_.IsNull(); }
  bool IsSequence() const { return node_.IsSequence(); }
  size_t size() const { return node_.size(); }
  ConfigNode operator[](size_t i) const;

  double Double(const std::string& key, double fallback) const;
  double Double(const std::string& key) const;
  int Int(const std::string& key, int fallback) const;
  int Int(const std::string& key) const;
  bool Bool(const std::string& key, bool fallback) const;
  std::string String(const std::string& key, const std::string& fallback) const;
  std::string String(const std::string& key) const;
  /// A [lo, hi] pair; a single number n reads as [n, n]. Refuses lo > hi.
  std::pair<double, double> Range(const std::string& key, std::pair<double, double> fallback) const;
  std::pair<double, double> Range(const std::string& key) const;
  std::array<double, 3> Vec3(const std::string& key, std::array<double, 3> fallback) const;
  /// The required sequence `key` of exactly `n` finite numbers; `form` names
  /// it in the rule ("[x, y, z, qw, qx, qy, qz]").
  std::vector<double> Numbers(const std::string& key, size_t n, const std::string& form) const;

  /// Throws unless `key`'s value satisfies lo <= v (and v <= hi); the rule text
  /// is OptionChecks' ("must be >= 0", "must be in [0, 1]"). For one value
  /// checked as it is read; an options struct's rules belong in its own check
  /// (core/option_checks.h), run on the parsed struct.
  void RequireMin(const std::string& key, double v, double lo) const;
  void RequireInRange(const std::string& key, double v, double lo, double hi) const;
  void RequireRangeWithin(const std::string& key, std::pair<double, double> r, double lo,
                          double hi) const;
  /// Throws InputError for `key` with a caller-supplied rule.
  [[noreturn]] void Fail(const std::string& key, const std::string& value,
                         const std::string& rule) const;

  /// Refuses any key of this map not in `allowed`.
  void RequireKnownKeys(const std::set<std::string>& allowed) const;

 private:
  ConfigNode(YAML::Node node, std::string file, std::string path)
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}
  std::string FieldName(const std::string& key) const;
  std::string ValueText(const std::string& key) const;
  YAML::Node Get(const std::string& key) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
};

}  // namespace stowsim
