// ContactDetector — foot contact from the F/T sensor's normal force, with
// hysteresis and a minimum dwell (the contact flags and touchdown / liftoff
// events that drive the EKF's leg-kinematics updates and its impact-adapted
// process noise, Parallel Ankle Kinematics and Momentum Coordination §4.3).
//
//   not in contact → in contact:  f_n > force_on  for dwell_ticks consecutive ticks
//   in contact → not in contact:  f_n < force_off for dwell_ticks consecutive ticks
//
// force_on > force_off gives a band in which the state never changes, and the
// dwell rejects single-tick spikes (impact ringing, sensor noise), so a force
// hovering around either threshold cannot chatter. The normal force is the
// compressive component along the sole normal [N] (positive when the ground
// pushes on the foot), e.g. F_z of the foot F/T sensor in the foot frame.
// A non-finite force is ignored (state held, dwell counter reset) and counted.
#pragma once

#include <cstdint>

#include "poise/common/fields.hpp"

namespace poise {

/// Thresholds for one foot. Defaults for a 45 kg robot (441 N full weight, so
/// 60 N ≈ 14 % and 30 N ≈ 7 % of the body weight).
struct ContactDetectorConfig {
  double force_on{60.0};   ///< touchdown threshold on the normal force [N]
  double force_off{30.0};  ///< liftoff threshold [N]; must be < force_on
  int dwell_ticks{3};      ///< consecutive ticks beyond a threshold before switching (≥ 1)

  template <class V>
  static void fields(V& v) {
    v("force_on", &ContactDetectorConfig::force_on, field::finite("a finite force [N]"), "N", "touchdown threshold on the normal force");
    v("force_off", &ContactDetectorConfig::force_off, field::finite("a finite force [N]"), "N", "liftoff threshold; < force_on");
    v("dwell_ticks", &ContactDetectorConfig::dwell_ticks, field::in(1, 10000), "ticks",
      "consecutive ticks beyond a threshold before switching");
  }

  /// Throws std::invalid_argument naming `<prefix>.<field>`, its value and the
  /// valid range: force_on, force_off finite; force_on > force_off;
  /// 1 ≤ dwell_ticks ≤ 10000. Not RT-safe (configure time).
  void validate(const char* prefix = "ContactDetectorConfig") const;
};

/// Event reported by ContactDetector::update for the tick.
enum class ContactEvent : std::uint8_t {
  kNone = 0,
  kTouchdown,  ///< the foot just entered contact
  kLiftoff,    ///< the foot just left contact
};

const char* to_string(ContactEvent e);

/// One foot's contact state machine. update() and every accessor are RT-safe
/// (no allocation, no exception).
class ContactDetector {
 public:
  /// Validates the config (throws std::invalid_argument). Starts not in contact.
  explicit ContactDetector(const ContactDetectorConfig& config = ContactDetectorConfig{});

  /// Feeds one normal-force sample [N]; returns the event of this tick. RT-safe.
  ContactEvent update(double normal_force);

  /// Forces the state (e.g. at initialization standing on both feet). RT-safe.
  void reset(bool in_contact);

  bool inContact() const { return in_contact_; }
  /// Ticks since the last switch (saturates at INT32_MAX).
  std::int32_t ticksInState() const { return ticks_in_state_; }
  /// Non-finite force samples seen since construction.
  std::uint64_t nonFiniteCount() const { return non_finite_; }
  const ContactDetectorConfig& config() const { return config_; }

 private:
  ContactDetectorConfig config_;
  bool in_contact_{false};
  int pending_{0};  // consecutive ticks beyond the threshold that would switch
  std::int32_t ticks_in_state_{0};
  std::uint64_t non_finite_{0};
};

}  // namespace poise
