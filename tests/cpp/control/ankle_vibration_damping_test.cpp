// AnkleVibrationDamping: nothing while disabled or unloaded, Δq = s g aᵀω_f on each axis with the share clamped,
// the rate's first-order low-pass, a non-finite rate ignored, the config's ranges naming the field.
#define BOOST_TEST_MODULE ankle_vibration_damping
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>

#include "poise/control/actuation/ankle_vibration_damping.hpp"
#include "support/validation.hpp"

using namespace poise;

namespace {
VibrationDampingConfig enabled() {
  VibrationDampingConfig c;
  c.enabled = true;
  c.gain_roll = 0.2;
  c.gain_pitch = 0.5;
  c.cutoff = 10.0;
  return c;
}
const Vec3 kRollAxis(1.0, 0.0, 0.0), kPitchAxis(0.0, 1.0, 0.0);
}  // namespace

BOOST_AUTO_TEST_CASE(offsets_each_ankle_axis_by_its_gain_times_the_rate_along_it) {
  AnkleVibrationDamping d(enabled(), 0.001);
  d.update(Vec3::Zero());
  for (int k = 0; k < 2000; ++k) d.update(Vec3(0.1, -0.4, 3.0));  // settled; yaw has no ankle axis
  const Vec2 full = d.offset(kRollAxis, kPitchAxis, 1.0);
  BOOST_TEST(std::abs(full[0] - 0.2 * 0.1) < 1e-12);
  BOOST_TEST(std::abs(full[1] - 0.5 * -0.4) < 1e-12);
  BOOST_TEST((d.offset(kRollAxis, kPitchAxis, 0.25) - 0.25 * full).norm() < 1e-15);
  BOOST_TEST((d.offset(kRollAxis, kPitchAxis, 3.0) - full).norm() < 1e-15);  // a share above 1 is 1
  BOOST_TEST(d.offset(kRollAxis, kPitchAxis, 0.0).norm() == 0.0);           // an unloaded foot: nothing
  // an axis turned by 90° about z sees the other component
  BOOST_TEST(std::abs(d.offset(Vec3(0.0, 1.0, 0.0), kPitchAxis, 1.0)[0] - 0.2 * -0.4) < 1e-12);
  VibrationDampingConfig off = enabled();
  off.enabled = false;
  AnkleVibrationDamping idle(off, 0.001);
  idle.update(Vec3(1.0, 1.0, 1.0));
  BOOST_TEST(idle.offset(kRollAxis, kPitchAxis, 1.0).norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(low_passes_the_rate_and_ignores_a_non_finite_one) {
  const double dt = 0.001, fc = 10.0;
  AnkleVibrationDamping d(enabled(), dt);
  d.update(Vec3::Zero());
  const int n = 16;  // one time constant 1/(2π f_c) ≈ 16 ms
  for (int k = 0; k < n; ++k) d.update(Vec3(0.0, 1.0, 0.0));
  const double a = 2.0 * M_PI * fc * dt / (1.0 + 2.0 * M_PI * fc * dt);
  BOOST_TEST(std::abs(d.filteredRate().y() - (1.0 - std::pow(1.0 - a, n))) < 1e-12);
  BOOST_TEST(std::abs(d.filteredRate().y() - (1.0 - std::exp(-1.0))) < 0.02);
  const Vec3 kept = d.filteredRate();
  d.update(Vec3(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0));
  BOOST_TEST(d.filteredRate() == kept);
  d.reset();
  d.update(Vec3(0.0, 2.0, 0.0));  // the low-pass starts at its input
  BOOST_TEST(d.filteredRate().y() == 2.0);
}

BOOST_AUTO_TEST_CASE(refuses_out_of_range_fields_naming_them) {
  VibrationDampingConfig c = enabled();
  c.gain_pitch = 2.0;
  BOOST_TEST(poise::test::validateThrowsNaming(c, "VibrationDampingConfig.gain_pitch"));
  c = enabled();
  c.cutoff = 0.0;
  BOOST_TEST(poise::test::validateThrowsNaming(c, "VibrationDampingConfig.cutoff"));

  BOOST_CHECK_THROW(AnkleVibrationDamping(enabled(), 0.0), std::invalid_argument);
}
