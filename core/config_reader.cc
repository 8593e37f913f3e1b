#include "core/config_reader.h"

#include <cmath>

#include "core/errors.h"
#include "core/option_checks.h"

namespace stowsim {

ConfigNode ConfigNode::LoadFile(const std::string& path) {
  try {
    return ConfigNode(YAML::LoadFile(path), path, "");
  } catch (const YAML::BadFile&) {
    ThrowInputError(path, "file", "unreadable", "must exist and be readable");
  } catch (const YAML::Exception& e) {
    ThrowInputError(path, "line " + std::to_string(e.mark.line + 1), "invalid YAML", e.msg);
  }
}

ConfigNode ConfigNode::LoadString(const std::string& text, const std::string& file) {
  try {
    return ConfigNode(YAML::Load(text), file, "");
  } catch (const YAML::Exception& e) {
    ThrowInputError(file, "line " + std::to_string(e.mark.line + 1), "invalid YAML", e.msg);
  }
}

std::string ConfigNode::FieldName(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

std::string ConfigNode::ValueText(const std::string& key) const {
  const YAML::Node v = Get(key);
  if (!v.IsDefined()) return "(missing)";
  YAML::Emitter out;
  out << YAML::Flow << v;
  return out.c_str();
}

YAML::Node ConfigNode::Get(const std::string& key) const {
  if (!node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  return node_[key];
}

bool ConfigNode::Has(const std::string& key) const {
  const YAML::Node v = Get(key);
  return v.IsDefined() && !v.IsNull();
}

void ConfigNode::Fail(const std::string& key, const std::string& value,
                      const std::string& rule) const {
  ThrowInputError(file_, FieldName(key), value, rule);
}

ConfigNode ConfigNode::Child(const std::string& key, bool required) const {
  if (!Has(key)) {
    if (required) Fail(key, "(missing)", "is required");
    return ConfigNode(YAML::Node(YAML::NodeType::Undefined), file_, FieldName(key));
  }
  const YAML::Node v = Get(key);
  if (!v.IsMap() && !v.IsSequence()) Fail(key, ValueText(key), "must be a map or a list");
  return ConfigNode(v, file_, FieldName(key));
}

ConfigNode ConfigNode::operator[](size_t i) const {
  return ConfigNode(node_[i], file_, path_ + "[" + std::to_string(i) + "]");
}

double ConfigNode::Double(const std::string& key) const {
  if (!Has(key)) Fail(key, "(missing)", "is required");
  double v = 0;
  try {
    v = Get(key).as<double>();
  } catch (const YAML::Exception&) {
    Fail(key, ValueText(key), "must be a number");
  }
  if (!std::isfinite(v)) Fail(key, ValueText(key), "must be finite");
  return v;
}

double ConfigNode::Double(const std::string& key, double fallback) const {
  return Has(key) ? Double(key) : fallback;
}

int ConfigNode::Int(const std::string& key) const {
  const double v = Double(key);
  if (v != std::floor(v) || std::abs(v) > 2e9) Fail(key, ValueText(key), "must be an integer");
  return static_cast<int>(v);
}

int ConfigNode::Int(const std::string& key, int fallback) const {
  return Has(key) ? Int(key) : fallback;
}

bool ConfigNode::Bool(const std::string& key, bool fallback) const {
  if (!Has(key)) return fallback;
  try {
    return Get(key).as<bool>();
  } catch (const YAML::Exception&) {
    Fail(key, ValueText(key), "must be true or false");
  }
}

std::string ConfigNode::String(const std::string& key) const {
  if (!Has(key)) Fail(key, "(missing)", "is required");
  const YAML::Node v = Get(key);
  if (!v.IsScalar()) Fail(key, ValueText(key), "must be a string");
  return v.as<std::string>();
}

std::string ConfigNode::String(const std::string& key, const std::string& fallback) const {
  return Has(key) ? String(key) : fallback;
}

std::pair<double, double> ConfigNode::Range(const std::string& key) const {
  if (!Has(key)) Fail(key, "(missing)", "is required");
  const YAML::Node v = Get(key);
  if (v.IsScalar()) {
    const double x = Double(key);
    return {x, x};
  }
  if (!v.IsSequence() || v.size() != 2) Fail(key, ValueText(key), "must be [min, max]");
  double lo = 0, hi = 0;
  try {
    lo = v[0].as<double>();
    hi = v[1].as<double>();
  } catch (const YAML::Exception&) {
    Fail(key, ValueText(key), "must be [min, max] of numbers");
  }
  if (!std::isfinite(lo) || !std::isfinite(hi)) Fail(key, ValueText(key), "must be finite");
  if (lo > hi) Fail(key, ValueText(key), "min must be <= max");
  return {lo, hi};
}

std::pair<double, double> ConfigNode::Range(const std::string& key,
                                            std::pair<double, double> fallback) const {
  return Has(key) ? Range(key) : fallback;
}

std::array<double, 3> ConfigNode::Vec3(const std::string& key,
                                       std::array<double, 3> fallback) const {
  if (!Has(key)) return fallback;
  const std::vector<double> v = Numbers(key, 3, "[x, y, z]");
  return {v[0], v[1], v[2]};
}

std::vector<double> ConfigNode::Numbers(const std::string& key, size_t n,
                                        const std::string& form) const {
  if (!Has(key)) Fail(key, "(missing)", "is required: " + form);
  const YAML::Node v = Get(key);
  if (!v.IsSequence() || v.size() != n) Fail(key, ValueText(key), "must be " + form);
  std::vector<double> out(n);
  try {
    for (size_t i = 0; i < n; ++i) out[i] = v[i].as<double>();
  } catch (const YAML::Exception&) {
    Fail(key, ValueText(key), "must be " + form + " of numbers");
  }
  for (double x : out) {
    if (!std::isfinite(x)) Fail(key, ValueText(key), "must be finite");
  }
  return out;
}

void ConfigNode::RequireMin(const std::string& key, double v, double lo) const {
  OptionChecks checks;
  checks.AtLeast(FieldName(key), v, lo);
  checks.ThrowInputErrorIfAny(file_);
}

void ConfigNode::RequireInRange(const std::string& key, double v, double lo, double hi) const {
  OptionChecks checks;
  checks.InRange(FieldName(key), v, lo, hi);
  checks.ThrowInputErrorIfAny(file_);
}

void ConfigNode::RequireRangeWithin(const std::string& key, std::pair<double, double> r, double lo,
                                    double hi) const {
  OptionChecks checks;
  checks.RangeWithin(FieldName(key), r, lo, hi);
  checks.ThrowInputErrorIfAny(file_);
}

void ConfigNode::RequireKnownKeys(const std::set<std::string>& allowed) const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) {  // "[a, b]: 1" or "? {x: 1}": YAML allows it, a config does not
      YAML::Emitter text;
      text << YAML::Flow << kv.first;
      Fail("(key)", text.c_str(), "a field name must be a plain word");
    }
    const std::string key = kv.first.as<std::string>();
    if (allowed.count(key) == 0) {
      std::string known;
      for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
      Fail(key, ValueText(key), "unknown field (known: " + known + ")");
    }
  }
}

}  // namespace stowsim
