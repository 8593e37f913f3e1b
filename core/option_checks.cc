#include "core/option_checks.h"

#include <stdexcept>

#include "core/errors.h"

namespace stowsim {

std::string Violation::Message() const { return field + " = " + value + ", " + rule; }

std::string NumberText(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

void OptionChecks::AddText(std::string_view field, std::string value, std::string_view rule) {
  violations_.push_back({std::string(field), std::move(value), std::string(rule)});
}

bool OptionChecks::AtLeast(std::string_view field, double value, double lo) {
  if (value >= lo) return true;
  Add(field, value, "must be >= " + NumberText(lo));
  return false;
}

bool OptionChecks::Above(std::string_view field, double value, double lo) {
  if (value > lo) return true;
  Add(field, value, "must be > " + NumberText(lo));
  return false;
}

bool OptionChecks::InRange(std::string_view field, double value, double lo, double hi) {
  if (value >= lo && value <= hi) return true;
  Add(field, value, "must be in [" + NumberText(lo) + ", " + NumberText(hi) + "]");
  return false;
}

bool OptionChecks::RangeWithin(std::string_view field, std::pair<double, double> range, double lo,
                               double hi) {
  if (range.first >= lo && range.second <= hi) return true;
  Add(field, "[" + NumberText(range.first) + ", " + NumberText(range.second) + "]",
      "must lie within [" + NumberText(lo) + ", " + NumberText(hi) + "]");
  return false;
}

void OptionChecks::Include(std::string_view section, const OptionChecks& inner) {
  for (const Violation& v : inner.violations_) {
    violations_.push_back({std::string(section) + "." + v.field, v.value, v.rule});
  }
}

void OptionChecks::Include(const OptionChecks& inner) {
  violations_.insert(violations_.end(), inner.violations_.begin(), inner.violations_.end());
}

std::string OptionChecks::Message() const {
  return violations_.empty() ? std::string() : violations_.front().Message();
}

void OptionChecks::ThrowInputErrorIfAny(const std::string& source) const {
  if (violations_.empty()) return;
  const Violation& v = violations_.front();
  ThrowInputError(source, v.field, v.value, v.rule);
}

void OptionChecks::ThrowInvalidArgumentIfAny(const std::string& what) const {
  if (!violations_.empty()) throw std::invalid_argument(what + ": " + Message());
}

}  // namespace stowsim
