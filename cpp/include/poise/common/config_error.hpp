// The one format of a configuration error, so that every validate() reads
// alike: "<Owner>.<field> = <value>: expected <what>". Configure time only
// (throws, allocates).
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace poise {

/// Throws std::invalid_argument "<owner>.<field> = <value>: expected <expected>".
[[noreturn]] inline void throwConfigError(const std::string& owner, const char* field, double value,
                                          const std::string& expected) {
  std::ostringstream os;
  os << owner << '.' << field << " = " << value << ": expected " << expected;
  throw std::invalid_argument(os.str());
}

/// throwConfigError unless `value` is finite and in [lo, hi].
inline void requireConfigRange(const std::string& owner, const char* field, double value, double lo, double hi,
                               const std::string& expected) {
  if (!std::isfinite(value) || value < lo || value > hi) throwConfigError(owner, field, value, expected);
}

}  // namespace poise
