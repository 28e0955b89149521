// Support-base planning while walking: the walking target rule of the planner (the landing foot's ZMP point at the
// virtual ZMP less the walk's DCM offset), the unclamped danger time, and SupportBaseStepping on a scripted single
// support — the MPC's footstep stands while it catches the predicted capture point, a push that it cannot catch
// re-plans the swing (latched until the swing ends), a swing out of reach on schedule lands sooner as the measured
// ZMP runs to the toe, the configuration's errors name the field, and update() allocates nothing.
#define BOOST_TEST_MODULE support_base_stepping
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include "poise/control/balance/balance_indicators.hpp"
#include "poise/control/walking/support_base_stepping.hpp"
#include "support/allocation_counter.hpp"

using namespace poise;

namespace {

constexpr double kG = 9.81, kMass = 45.0, kHeight = 0.8, kFtHeight = 0.02, kMinForce = 30.0;
const Vec2 kZmpOffset(0.02, 0.0);
const Vec2 kDcmOffset(0.066, -0.037);  // the periodic gait's DCM over a landing left foot (ahead, inward)

SupportBaseSteppingConfig config() {
  SupportBaseSteppingConfig c;
  c.enabled = true;
  c.capture_margin = 0.01;
  c.planner.min_swing_duration = 0.2;
  c.planner.max_swing_duration = 0.45;
  c.planner.danger_margin = 0.01;
  c.planner.max_step_length = 0.6;
  c.planner.min_step_width = 0.12;
  c.planner.max_step_width = 0.4;
  return c;
}

// The right foot stands at (0, −0.09) with its measured ZMP at zmp (sole frame), the left swings.
ReferenceContext context(const Vec3& com, const Vec3& v_com, const Vec2& zmp = Vec2(0.02, 0.0)) {
  ReferenceContext ctx;
  ctx.mass = kMass;
  ctx.p_sole_world = {Vec3(-0.1, 0.09, 0.05), Vec3(0.0, -0.09, 0.0)};
  ctx.p_com_world = com;
  ctx.v_com_world = v_com;
  const double fz = kMass * kG;
  ctx.normal_force = {0.0, fz};
  ctx.ft_force_sole[1] = Vec3(0.0, 0.0, fz);
  ctx.ft_torque_sole[1] = Vec3(zmp.y() * fz, -zmp.x() * fz, 0.0);  // r × F, r from the sensor (h above the sole)
  return ctx;
}

SupportBaseSteppingInput input(double time_in_phase = 0.1) {
  SupportBaseSteppingInput in;
  in.stance_side = FootSide::kRight;
  in.time_in_phase = time_in_phase;
  in.swing_duration = 0.3;
  in.switch_delay = 0.05;
  in.mpc_target_sole = Vec3(0.2, 0.09, 0.0);
  in.target_yaw = 0.0;
  in.dcm_offset = kDcmOffset;
  return in;
}

SupportBaseStepping stepping(const SupportBaseSteppingConfig& c = config()) {
  SupportBaseStepping s(c, kZmpOffset, kFtHeight, kMinForce);
  s.activate(kMass, kG, kHeight);
  return s;
}

}  // namespace

BOOST_AUTO_TEST_CASE(walking_the_landing_foot_goes_where_the_gait_has_it_relative_to_the_dcm) {
  gmc::SupportBasePlannerConfig c = config().planner;
  c.zmp_offset_sole = kZmpOffset;
  const gmc::SupportBasePlanner pl(c, gmc::capturePointPd(), gmc::GlobalBody{kMass, kG}, kHeight);
  gmc::SupportBaseInput in;
  in.stance_sole = Vec3(0.0, -0.09, 0.0);
  in.swing_side = 1.0;
  in.cm = Vec3(0.05, -0.03, kHeight);
  in.cm_velocity = Vec3(0.6, 0.1, 0.0);
  in.time_to_touchdown = 0.2;
  in.dcm_offset = kDcmOffset;
  const gmc::SupportBasePlan plan = pl.plan(in);
  BOOST_REQUIRE(plan.valid);
  BOOST_TEST(!plan.reach_limited);
  // translation damping 0.5: the virtual ZMP is the capture point at the touchdown
  BOOST_TEST((plan.virtual_zmp - plan.capture_point_touchdown).norm() < 1e-9);
  BOOST_TEST((plan.target_zmp_point - (plan.virtual_zmp - kDcmOffset)).norm() < 1e-12);
  // standing's rule for the same state (no offset): the innermost point of the support base
  in.dcm_offset = Vec2::Constant(std::nan(""));
  in.cm_velocity = Vec3(0.2, 0.05, 0.0);
  const gmc::SupportBasePlan standing = pl.plan(in);
  BOOST_REQUIRE(!standing.reach_limited);
  BOOST_TEST((0.5 * (standing.target_zmp_point + Vec2(0.02, -0.09)) - standing.virtual_zmp).norm() < 1e-12);
}

BOOST_AUTO_TEST_CASE(the_danger_time_is_the_zmps_time_to_the_dangerous_zone_unclamped) {
  gmc::SupportBasePlannerConfig c = config().planner;
  const gmc::SupportBasePlanner pl(c, gmc::GmcPdConfig{}, gmc::GlobalBody{kMass, kG}, kHeight);
  ConvexPolygon sole;
  sole.build(soleCorners(Vec3::Zero(), Mat3::Identity(), 0.14, 0.08, 0.05));
  BOOST_TEST(std::abs(pl.dangerTime(sole, Vec2(0.1, 0.0), Vec2(0.4, 0.0), 1.0) - 0.075) < 1e-6);  // < min swing
  BOOST_TEST(pl.dangerTime(sole, Vec2(0.135, 0.0), Vec2(0.4, 0.0), 1.0) == 0.0);
  BOOST_TEST(pl.dangerTime(sole, Vec2::Zero(), Vec2::Zero(), 0.3) == 0.3);
  BOOST_TEST(pl.dangerTime(sole, Vec2(std::nan(""), 0.0), Vec2::Zero(), 0.3) == 0.0);
}

BOOST_AUTO_TEST_CASE(the_mpcs_footstep_stands_while_it_catches_the_capture_point) {
  SupportBaseStepping s = stepping();
  const ReferenceContext ctx = context(Vec3(0.05, -0.03, kHeight), Vec3(0.48, 0.1, 0.0));
  SupportBaseSteppingOutput out;
  BOOST_TEST(!s.update(ctx, input(), out));
  BOOST_TEST(!s.active());
  BOOST_TEST(s.state().steps == 0);
  BOOST_TEST(s.state().capture_distance > 0.01);
  // disabled: never
  SupportBaseSteppingConfig off = config();
  off.enabled = false;
  SupportBaseStepping none = stepping(off);
  BOOST_TEST(!none.enabled());
  BOOST_TEST(!none.update(context(Vec3(0.05, -0.03, kHeight), Vec3(2.0, 0.0, 0.0)), input(), out));
}

BOOST_AUTO_TEST_CASE(a_push_the_mpcs_footstep_cannot_catch_replans_the_swing_until_it_ends) {
  SupportBaseStepping s = stepping();
  const ReferenceContext ctx = context(Vec3(0.05, -0.03, kHeight), Vec3(1.0, 0.1, 0.0));
  SupportBaseSteppingOutput out;
  BOOST_REQUIRE(s.update(ctx, input(), out));
  const SupportBaseSteppingState& st = s.state();
  BOOST_TEST(st.active);
  BOOST_TEST(st.steps == 1);
  BOOST_TEST(st.capture_distance < 0.0);
  // the pivot: the stance sole's point nearest the capture point, inside the dangerous zone's edge (toe 0.14 − 0.01)
  BOOST_TEST(std::abs(st.cop.x() - 0.13) < 1e-12);
  // the capture point predicted about it to the ZMP's switch, the target at that capture point less b
  const double w = std::sqrt(kG / kHeight), t = 0.2 + 0.05;
  const Vec2 cp0 = ctx.p_com_world.head<2>() + ctx.v_com_world.head<2>() / w;
  const Vec2 cp_td = st.cop + (cp0 - st.cop) * std::exp(w * t);
  BOOST_TEST((st.plan.capture_point_touchdown - cp_td).norm() < 1e-9);
  BOOST_TEST((st.plan.target_zmp_point - (cp_td - kDcmOffset)).norm() < 1e-9);
  BOOST_TEST((out.target_sole.head<2>() - (st.plan.target_zmp_point - kZmpOffset)).norm() < 1e-12);
  BOOST_TEST(out.swing_duration == 0.3);  // no measured ZMP yet: on schedule
  // latched: a calmer state next tick keeps the swing re-planned, the count once
  BOOST_TEST(s.update(context(Vec3(0.05, -0.03, kHeight), Vec3(0.48, 0.1, 0.0)), input(0.101), out));
  BOOST_TEST(s.state().steps == 1);
  s.endSwing();
  BOOST_TEST(!s.active());
  BOOST_TEST(!s.update(context(Vec3(0.05, -0.03, kHeight), Vec3(0.48, 0.1, 0.0)), input(), out));
}

BOOST_AUTO_TEST_CASE(a_replanned_swing_lands_as_the_measured_zmp_reaches_the_toe) {
  for (const bool adapt : {true, false}) {
    SupportBaseSteppingConfig c = config();
    c.adapt_touchdown = adapt;
    c.planner.max_step_length = 0.4;  // out of reach on schedule: 0.62 − 0.066 m wanted
    SupportBaseStepping s = stepping(c);
    // the measured ZMP runs forward at 0.4 m/s for 0.25 s, to 0.1 m ahead of the sole frame (the toe's zone at 0.13)
    for (int i = 0; i <= 250; ++i) s.measure(context(Vec3::Zero(), Vec3::Zero(), Vec2(0.1 - 0.4 * (250 - i) * 1e-3, 0.0)));
    SupportBaseSteppingOutput out;
    BOOST_REQUIRE(s.update(context(Vec3(0.05, -0.03, kHeight), Vec3(1.0, 0.1, 0.0)), input(0.05), out));
    if (adapt) {
      // 0.075 s to the zone: at 0.125 s, but never sooner than the shortest swing
      BOOST_TEST(out.swing_duration == 0.2);
      BOOST_TEST(s.state().swing_duration == 0.2);
      // the plan is for that touchdown: the capture point predicted over 0.15 + 0.05 s
      BOOST_TEST(s.state().plan.capture_point_touchdown.x() < 0.62);
      // within reach on schedule, the schedule stands
      SupportBaseSteppingConfig far = c;
      far.planner.max_step_length = 1.0;
      SupportBaseStepping t = stepping(far);
      for (int i = 0; i <= 250; ++i) t.measure(context(Vec3::Zero(), Vec3::Zero(), Vec2(0.1 - 0.4 * (250 - i) * 1e-3, 0.0)));
      BOOST_REQUIRE(t.update(context(Vec3(0.05, -0.03, kHeight), Vec3(1.0, 0.1, 0.0)), input(0.05), out));
      BOOST_TEST(out.swing_duration == 0.3);
    } else {
      BOOST_TEST(out.swing_duration == 0.3);
    }
  }
}

BOOST_AUTO_TEST_CASE(bad_configurations_name_the_field) {
  SupportBaseSteppingConfig c = config();
  c.capture_margin = 0.7;
  try {
    SupportBaseStepping s(c, kZmpOffset, kFtHeight, kMinForce);
    BOOST_FAIL("accepted capture_margin 0.7");
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find("capture_margin") != std::string::npos);
  }
  c = config();
  c.planner.max_step_length = -1.0;
  try {
    SupportBaseStepping s(c, kZmpOffset, kFtHeight, kMinForce);
    BOOST_FAIL("accepted planner.max_step_length -1");
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find("planner.max_step_length") != std::string::npos, e.what());
  }
  SupportBaseStepping s(config(), kZmpOffset, kFtHeight, kMinForce);
  BOOST_CHECK_THROW(s.activate(0.0, kG, kHeight), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(update_allocates_nothing) {
  SupportBaseStepping s = stepping();
  const ReferenceContext calm = context(Vec3(0.05, -0.03, kHeight), Vec3(0.48, 0.1, 0.0));
  const ReferenceContext pushed = context(Vec3(0.05, -0.03, kHeight), Vec3(1.0, 0.1, 0.0), Vec2(0.12, 0.0));
  SupportBaseSteppingOutput out;
  const long before = poise::test::heapAllocations();
  bool any = false;
  for (int i = 0; i < 200; ++i) {
    const ReferenceContext& ctx = i < 100 ? calm : pushed;
    s.measure(ctx);
    any |= s.update(ctx, input(0.05 + 1e-3 * i), out);
  }
  const long after = poise::test::heapAllocations();
  BOOST_TEST(any);
  BOOST_TEST(after - before == 0);
}
