#pragma once
/// @file One way to validate options and configs (STYLE.md §4).
///
/// Each options struct has its check beside it, in its own module:
/// `OptionChecks CheckFoo(const Foo&)` records every rule the fields break,
/// in the order the fields are documented, and changes nothing. The caller
/// turns the first violation into the project's one-line message:
///
///     CheckSceneConfig(c).ThrowInputErrorIfAny(c.file);
///         // InputError "scenes/x.yaml: walls.nodes = 100, must be in [4, 64]"
///     CheckTrainOptions(o).ThrowInputErrorIfAny(kCommandLine);
///         // InputError "command line: --epochs = 0, must be >= 1" (fields named by flag)
///     CheckDepthNoiseConfig(c).ThrowInvalidArgumentIfAny("DepthNoiseConfig");
///         // std::invalid_argument, for options handed to a function in code
///
/// A config file's reader parses first (types, unknown keys, missing fields)
/// and then runs the struct's check, so a struct built in code is held to the
/// same rules as one read from a file. Every shorthand rule fails on NaN.

#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace stowsim {

/// The source that names command-line flags: fields are the flags ("--epochs").
inline constexpr char kCommandLine[] = "command line";

/// One broken rule: "<field> = <value>, <rule>".
struct Violation {
  std::string field;  ///< dotted path in the file ("items.families[2].size.x") or a flag
  std::string value;  ///< the offending value as text
  std::string rule;   ///< what it must be ("must be >= 1")

  /// "<field> = <value>, <rule>".
  std::string Message() const;
};

/// Collects the violations of an options struct's rules (all of them, in the
/// order they were checked); the first is the one reported.
class OptionChecks {
 public:
  /// Records that `field` with `value` breaks `rule`. Values are written as
  /// `std::ostream <<` writes them (doubles in the default 6 significant
  /// digits: "0.15", "1e+06", "nan"); a std::string is taken as it is.
  template <typename T>
  void Add(std::string_view field, const T& value, std::string_view rule) {
    std::ostringstream text;
    text << value;
    AddText(field, text.str(), rule);
  }
  void Add(std::string_view field, const std::string& value, std::string_view rule) {
    AddText(field, value, rule);
  }
  /// Adds the violation unless `ok`; returns `ok`.
  template <typename T>
  bool Require(bool ok, std::string_view field, const T& value, std::string_view rule) {
    if (!ok) Add(field, value, rule);
    return ok;
  }

  /// "must be >= lo".
  bool AtLeast(std::string_view field, double value, double lo);
  /// "must be > lo".
  bool Above(std::string_view field, double value, double lo);
  /// "must be in [lo, hi]".
  bool InRange(std::string_view field, double value, double lo, double hi);
  /// A [min, max] pair inside [lo, hi]: value "[min, max]", "must lie within [lo, hi]".
  bool RangeWithin(std::string_view field, std::pair<double, double> range, double lo, double hi);

  /// Takes over `inner`'s violations with their fields under `section`
  /// ("depth_noise" + "sigma_base" -> "depth_noise.sigma_base").
  void Include(std::string_view section, const OptionChecks& inner);
  /// Takes over `inner`'s violations as they are.
  void Include(const OptionChecks& inner);

  bool ok() const { return violations_.empty(); }
  const std::vector<Violation>& violations() const { return violations_; }
  /// The first violation's "<field> = <value>, <rule>", or "" when there is none.
  std::string Message() const;

  /// Throws InputError "<source>: <field> = <value>, <rule>" for the first
  /// violation (ThrowInputError); `source` is the file, or kCommandLine.
  void ThrowInputErrorIfAny(const std::string& source) const;
  /// Throws std::invalid_argument "<what>: <field> = <value>, <rule>" for the
  /// first violation: options that reached a function from code.
  void ThrowInvalidArgumentIfAny(const std::string& what) const;

 private:
  void AddText(std::string_view field, std::string value, std::string_view rule);

  std::vector<Violation> violations_;
};

/// `value` as OptionChecks writes a double ("0.15", "1e+06", "nan").
std::string NumberText(double value);

}  // namespace stowsim
