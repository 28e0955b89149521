#include "poise/estimation/contact_detector.hpp"

#include "poise/common/config_error.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace poise {


void ContactDetectorConfig::validate(const char* prefix) const {
  checkRanges(prefix, *this);
  if (!(force_off < force_on)) {
    std::ostringstream os;
    os << "< force_on (" << force_on << " N) for hysteresis";
    throwConfigError(prefix, "force_off", force_off, os.str());
  }
}

const char* to_string(ContactEvent e) {
  switch (e) {
    case ContactEvent::kNone: return "none";
    case ContactEvent::kTouchdown: return "touchdown";
    case ContactEvent::kLiftoff: return "liftoff";
  }
  return "unknown";
}

ContactDetector::ContactDetector(const ContactDetectorConfig& config) : config_(config) {
  config_.validate();
}

void ContactDetector::reset(bool in_contact) {
  in_contact_ = in_contact;
  pending_ = 0;
  ticks_in_state_ = 0;
}

ContactEvent ContactDetector::update(double normal_force) {
  if (ticks_in_state_ < std::numeric_limits<std::int32_t>::max()) ++ticks_in_state_;
  if (!std::isfinite(normal_force)) {
    ++non_finite_;
    pending_ = 0;  // a gap in the data breaks the dwell
    return ContactEvent::kNone;
  }
  const bool beyond = in_contact_ ? (normal_force < config_.force_off) : (normal_force > config_.force_on);
  pending_ = beyond ? pending_ + 1 : 0;
  if (pending_ < config_.dwell_ticks) return ContactEvent::kNone;
  in_contact_ = !in_contact_;
  pending_ = 0;
  ticks_in_state_ = 0;
  return in_contact_ ? ContactEvent::kTouchdown : ContactEvent::kLiftoff;
}

}  // namespace poise
