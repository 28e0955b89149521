// ContactDetector: thresholds with hysteresis, minimum dwell, no chatter for a
// force hovering around a threshold, non-finite samples, config validation.
#define BOOST_TEST_MODULE contact_detector
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>

#include "poise/estimation/contact_detector.hpp"

namespace poise {
// Lets BOOST_TEST print events by name.
std::ostream& operator<<(std::ostream& os, ContactEvent e) { return os << to_string(e); }
}  // namespace poise

using namespace poise;

namespace {
ContactDetectorConfig config(double on, double off, int dwell) {
  ContactDetectorConfig c;
  c.force_on = on;
  c.force_off = off;
  c.dwell_ticks = dwell;
  return c;
}
}  // namespace

BOOST_AUTO_TEST_CASE(touchdown_and_liftoff_after_the_dwell) {
  ContactDetector d(config(60.0, 30.0, 3));
  BOOST_TEST(!d.inContact());
  BOOST_TEST(d.update(100.0) == ContactEvent::kNone);
  BOOST_TEST(d.update(100.0) == ContactEvent::kNone);
  BOOST_TEST(d.update(100.0) == ContactEvent::kTouchdown);  // third tick above 60 N
  BOOST_TEST(d.inContact());
  for (int k = 0; k < 10; ++k) BOOST_TEST(d.update(45.0) == ContactEvent::kNone);  // inside the band: hold
  BOOST_TEST(d.inContact());
  BOOST_TEST(d.update(10.0) == ContactEvent::kNone);
  BOOST_TEST(d.update(10.0) == ContactEvent::kNone);
  BOOST_TEST(d.update(10.0) == ContactEvent::kLiftoff);
  BOOST_TEST(!d.inContact());
  BOOST_TEST(d.ticksInState() == 0);
  d.update(45.0);
  BOOST_TEST(d.ticksInState() == 1);
}

BOOST_AUTO_TEST_CASE(single_tick_spikes_are_rejected) {
  ContactDetector d(config(60.0, 30.0, 3));
  // Spikes above force_on, two ticks long at most, never switch.
  for (int k = 0; k < 100; ++k) BOOST_TEST(d.update(k % 3 == 2 ? 20.0 : 200.0) == ContactEvent::kNone);
  BOOST_TEST(!d.inContact());
}

BOOST_AUTO_TEST_CASE(no_chatter_around_either_threshold) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 4.0);  // ±4 N sensor noise
  for (double centre : {60.0, 30.0, 45.0}) {
    for (bool start : {false, true}) {
      ContactDetector d(config(60.0, 30.0, 3));
      d.reset(start);
      int events = 0;
      for (int k = 0; k < 5000; ++k)
        if (d.update(centre + noise(rng)) != ContactEvent::kNone) ++events;
      // A force hovering at one threshold can switch at most once (into the
      // state it favours); it can never come back: the other threshold is 30 N away.
      BOOST_TEST(events <= 1, "centre " << centre << " start " << start << ": " << events << " events");
      if (centre == 45.0) BOOST_TEST(events == 0);
    }
  }
}

BOOST_AUTO_TEST_CASE(a_walking_force_profile_gives_one_event_per_transition) {
  // 1 kHz, 0.6 s steps: stance 0.4 s at ~440 N with ringing, swing 0.2 s at ~0 N.
  ContactDetector d(config(60.0, 30.0, 3));
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 5.0);
  int touchdowns = 0, liftoffs = 0;
  for (int k = 0; k < 6000; ++k) {
    const double t = (k % 600) * 1e-3;
    double f;
    if (t < 0.05) f = 440.0 * t / 0.05 * (1.0 + 0.3 * std::sin(2 * M_PI * 80.0 * t));  // impact ringing
    else if (t < 0.35) f = 440.0;
    else if (t < 0.40) f = 440.0 * (0.40 - t) / 0.05;
    else f = 0.0;
    const ContactEvent e = d.update(f + noise(rng));
    touchdowns += e == ContactEvent::kTouchdown;
    liftoffs += e == ContactEvent::kLiftoff;
  }
  BOOST_TEST(touchdowns == 10);
  BOOST_TEST(liftoffs == 10);
}

BOOST_AUTO_TEST_CASE(non_finite_force_holds_the_state_and_is_counted) {
  ContactDetector d(config(60.0, 30.0, 2));
  d.update(100.0);
  d.update(std::numeric_limits<double>::quiet_NaN());  // breaks the dwell
  BOOST_TEST(d.update(100.0) == ContactEvent::kNone);
  BOOST_TEST(d.update(100.0) == ContactEvent::kTouchdown);
  BOOST_TEST(d.update(std::numeric_limits<double>::infinity()) == ContactEvent::kNone);
  BOOST_TEST(d.inContact());
  BOOST_TEST(d.nonFiniteCount() == 2u);
}

BOOST_AUTO_TEST_CASE(config_validation_names_the_field) {
  auto message = [](const ContactDetectorConfig& c) -> std::string {
    try {
      c.validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  BOOST_TEST(message(config(60.0, 30.0, 3)) == "");
  BOOST_TEST(message(config(30.0, 60.0, 3)).find("ContactDetectorConfig.force_off = 60") == 0u);
  BOOST_TEST(message(config(60.0, 30.0, 0)) == "ContactDetectorConfig.dwell_ticks = 0: expected in [1, 10000]");
  BOOST_TEST(message(config(std::nan(""), 30.0, 3)).find("ContactDetectorConfig.force_on = nan") == 0u);
  ContactDetectorConfig bad = config(60.0, 60.0, 3);
  BOOST_CHECK_THROW(ContactDetector{bad}, std::invalid_argument);
  try {
    bad.validate("EkfConfig.contact");
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find("EkfConfig.contact.force_off") == 0u);
  }
}
