// The one format of a configuration error, so that every validate() reads
// alike: "<Owner>.<field> = <value>: expected <what>", and the one range check
// (requireConfig / checkRanges over a struct's field list, fields.hpp).
// Configure time only (throws, allocates).
#pragma once

#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "poise/common/fields.hpp"

namespace poise {

/// A number as the messages write it (an integer without a decimal point).
template <class T>
std::string configValueText(T value) {
  std::ostringstream os;
  if constexpr (std::is_integral_v<T>)
    os << static_cast<long long>(value);
  else
    os << value;
  return os.str();
}

/// Throws std::invalid_argument "<owner>.<field> = <value>: expected <expected>".
[[noreturn]] inline void throwConfigError(const std::string& owner, const std::string& field, const std::string& value,
                                          const std::string& expected) {
  throw std::invalid_argument(owner + '.' + field + " = " + value + ": expected " + expected);
}
[[noreturn]] inline void throwConfigError(const std::string& owner, const char* field, double value,
                                          const std::string& expected) {
  throwConfigError(owner, std::string(field), configValueText(value), expected);
}

/// throwConfigError unless `ok` (and a floating-point `value` is finite).
template <class T>
void requireConfig(bool ok, const std::string& owner, const char* field, T value, const std::string& expected) {
  if constexpr (std::is_floating_point_v<T>) ok = ok && std::isfinite(value);
  if (!ok) throwConfigError(owner, std::string(field), configValueText(value), expected);
}

/// throwConfigError unless `value` is finite and in [lo, hi].
inline void requireConfigRange(const std::string& owner, const char* field, double value, double lo, double hi,
                               const std::string& expected) {
  requireConfig(value >= lo && value <= hi, owner, field, value, expected);
}

/// The range as a reader sees it: "[0, 1]", "(0, 0.01]", "> 0", ">= 1", "finite", "any".
/// throwConfigError unless `values` has one entry per name, each finite and > 0 (`positive`) or >= 0; the
/// field is named `field[name]`. For per-actuator gains (`names` the actuator names, `unit` their unit).
template <class Vec, class Names>
void requirePerName(const std::string& owner, const char* field, const Vec& values, const Names& names, bool positive,
                    const char* unit) {
  if (static_cast<std::size_t>(values.size()) != names.size())
    throw std::invalid_argument(owner + "." + field + " has " + std::to_string(values.size()) +
                                " values: expected one per actuator (" + std::to_string(names.size()) + ")");
  for (std::size_t i = 0; i < names.size(); ++i) {
    const double v = values[static_cast<std::ptrdiff_t>(i)];
    const std::string name = std::string(field) + "[" + names[i] + "]";
    requireConfig(positive ? v > 0.0 : v >= 0.0, owner, name.c_str(), v,
                  std::string(positive ? "> 0 " : ">= 0 ") + unit);
  }
}

inline std::string rangeText(const field::Range& r) {
  if (!r.checked) return "any";
  std::ostringstream os;
  const bool lo = std::isfinite(r.lo), hi = std::isfinite(r.hi);
  if (lo && hi)
    os << (r.lo_open ? '(' : '[') << r.lo << ", " << r.hi << (r.hi_open ? ')' : ']');
  else if (lo)
    os << (r.lo_open ? "> " : ">= ") << r.lo;
  else if (hi)
    os << (r.hi_open ? "< " : "<= ") << r.hi;
  else
    os << "finite";
  return os.str();
}

/// What a violation of `r` says after "expected ".
inline std::string rangeExpected(const field::Range& r) {
  if (r.expected) return r.expected;
  const std::string t = rangeText(r);
  return (t[0] == '[' || t[0] == '(') ? "in " + t : t;
}

/// throwConfigError unless `value` is in the field's declared range.
template <class T>
void requireInRange(const std::string& owner, const char* field, T value, const field::Range& r) {
  if (!r.contains(static_cast<double>(value))) throwConfigError(owner, std::string(field), configValueText(value), rangeExpected(r));
}

namespace field {
template <class S>
struct RangeChecker {
  const S& s;
  const std::string& owner;
  template <class M>
  void operator()(const char* name, M S::*member, const Range& r, const char*, const char*) const {
    if constexpr (std::is_arithmetic_v<M> && !std::is_same_v<M, bool>) requireInRange(owner, name, s.*member, r);
  }
};
}  // namespace field

/// Checks every numeric field of `s` (not the nested structs: their own
/// validate() or a checkRanges of their own does) against its declared range,
/// in declaration order; the first violation throws "<owner>.<field> = …".
template <class S>
void checkRanges(const std::string& owner, const S& s) {
  field::RangeChecker<S> check{s, owner};
  S::fields(check);
}

/// A nested section's validate(), its message "<Section>.field = …" re-raised as "<owner>.<name>.field = …".
template <class S>
void validateNested(const std::string& owner, const char* name, const S& section) {
  try {
    section.validate();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    throw std::invalid_argument(owner + "." + name + "." + msg.substr(msg.find('.') + 1));
  }
}

}  // namespace poise
