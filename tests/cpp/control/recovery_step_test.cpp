// Ground-phase support-base planning (GMC §IV-A) and the standing recovery step built on it: the virtual ZMP's
// target against its closed form, the leg's reach, the touchdown time from the measured ZMP, non-finite inputs,
// the configurations' errors naming the field, and the step's phases on a scripted standing tick (trigger, swing
// side, unload, swing, touchdown, the new standing references) without allocation.
#define BOOST_TEST_MODULE recovery_step
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>

#include "poise/control/balance/balance_indicators.hpp"
#include "poise/control/balance/recovery_step.hpp"
#include "poise/control/gmc/support_base_planner.hpp"
#include "support/allocation_counter.hpp"
#include "support/validation.hpp"

using namespace poise;
using namespace poise::gmc;

namespace {

constexpr double kG = 9.81, kMass = 45.0, kHeight = 0.8;

SupportBasePlannerConfig plannerConfig() {
  SupportBasePlannerConfig c;
  c.min_swing_duration = 0.25;
  c.max_swing_duration = 0.45;
  c.danger_margin = 0.01;
  c.max_step_length = 0.4;
  c.min_step_width = 0.12;
  c.max_step_width = 0.4;
  c.zmp_offset_sole = Vec2(0.02, 0.0);
  return c;
}

SupportBasePlanner planner(const SupportBasePlannerConfig& c = plannerConfig()) {
  return SupportBasePlanner(c, GmcPdConfig{}, GlobalBody{kMass, kG}, kHeight);
}

// The closed form with the default PD law (ω_tH = ω₀, ζ = 1): z_v = c(T) + 2 v(T) / ω₀ (F_z = 0 at rest vertically).
Vec2 virtualZmpClosedForm(const Vec2& c0, const Vec2& v0, const Vec2& p, double t) {
  const double w = std::sqrt(kG / kHeight);
  const Vec2 c = p + (c0 - p) * std::cosh(w * t) + v0 * std::sinh(w * t) / w;
  const Vec2 v = (c0 - p) * w * std::sinh(w * t) + v0 * std::cosh(w * t);
  return c + 2.0 * v / w;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_virtual_zmp_sits_at_the_virtual_support_bases_innermost_point) {
  const SupportBasePlanner pl = planner();
  SupportBaseInput in;
  in.stance_sole = Vec3(0.0, -0.09, 0.0);  // the right foot stands, the left swings
  in.stance_yaw = 0.0;
  in.swing_side = 1.0;
  in.cm = Vec3(0.03, -0.03, kHeight);
  in.cm_velocity = Vec3(0.25, 0.05, 0.0);
  in.time_to_touchdown = 0.1;
  const SupportBasePlan plan = pl.plan(in);
  BOOST_REQUIRE(plan.valid);
  const Vec2 p_stance(0.02, -0.09);
  const Vec2 zv = virtualZmpClosedForm(in.cm.head<2>(), in.cm_velocity.head<2>(), p_stance, in.time_to_touchdown);
  BOOST_TEST((plan.virtual_zmp - zv).norm() < 1e-9);
  // within reach: the midpoint of the two ZMP points is the virtual ZMP
  BOOST_TEST(!plan.reach_limited);
  BOOST_TEST((0.5 * (plan.target_zmp_point + p_stance) - zv).norm() < 1e-9);
  BOOST_TEST((plan.target_sole.head<2>() - (plan.target_zmp_point - Vec2(0.02, 0.0))).norm() < 1e-12);
  // the faster the CM, the longer the step (the gradient's direction)
  SupportBaseInput faster = in;
  faster.cm_velocity.x() += 0.05;
  BOOST_TEST(pl.plan(faster).target_zmp_point.x() > plan.target_zmp_point.x());
}

BOOST_AUTO_TEST_CASE(the_target_stays_within_the_legs_reach_and_never_crosses) {
  const SupportBasePlanner pl = planner();
  SupportBaseInput in;
  in.stance_sole = Vec3(0.0, 0.09, 0.0);
  in.stance_yaw = 0.3;
  in.swing_side = -1.0;  // the right foot swings
  in.cm = Vec3(0.0, 0.2, kHeight);
  in.cm_velocity = Vec3(2.0, 0.8, 0.0);  // far forward and to the left: the wanted target crosses over
  in.time_to_touchdown = 0.3;
  const SupportBasePlan plan = pl.plan(in);
  BOOST_REQUIRE(plan.valid);
  BOOST_TEST(plan.reach_limited);
  const Eigen::Rotation2Dd heading(in.stance_yaw);
  const Vec2 p_stance = in.stance_sole.head<2>() + heading * Vec2(0.02, 0.0);
  const Vec2 local = heading.inverse() * (plan.target_zmp_point - p_stance);
  BOOST_TEST(std::abs(local.x() - 0.4) < 1e-12);
  BOOST_TEST(std::abs(local.y() + 0.12) < 1e-12);  // the right foot stays right of the left, at min width
}

BOOST_AUTO_TEST_CASE(the_touchdown_comes_when_the_measured_zmp_reaches_the_dangerous_zone) {
  const SupportBasePlanner pl = planner();
  ConvexPolygon sole;
  sole.build(soleCorners(Vec3::Zero(), Mat3::Identity(), 0.14, 0.08, 0.05));
  // from the sole frame's origin forward at 0.4 m/s: the zone starts 0.13 m ahead
  BOOST_TEST(std::abs(pl.touchdownTime(sole, Vec2::Zero(), Vec2(0.4, 0.0)) - 0.325) < 1e-6);
  // already in the zone: the shortest swing; slower than the longest: the longest
  BOOST_TEST(pl.touchdownTime(sole, Vec2(0.135, 0.0), Vec2(0.4, 0.0)) == 0.25);
  BOOST_TEST(pl.touchdownTime(sole, Vec2::Zero(), Vec2(0.1, 0.0)) == 0.45);
  BOOST_TEST(pl.touchdownTime(sole, Vec2::Zero(), Vec2::Zero()) == 0.45);
  // fast: clamped to the shortest
  BOOST_TEST(pl.touchdownTime(sole, Vec2::Zero(), Vec2(0.0, -1.0)) == 0.25);
}

BOOST_AUTO_TEST_CASE(non_finite_inputs_give_no_target_and_no_nan) {
  const SupportBasePlanner pl = planner();
  SupportBaseInput in;
  in.cm = Vec3(std::numeric_limits<double>::quiet_NaN(), 0.0, kHeight);
  const SupportBasePlan plan = pl.plan(in);
  BOOST_TEST(!plan.valid);
  BOOST_TEST(plan.target_sole.allFinite());
  ConvexPolygon sole;
  sole.build(soleCorners(Vec3::Zero(), Mat3::Identity(), 0.14, 0.08, 0.05));
  BOOST_TEST(pl.touchdownTime(sole, Vec2(std::numeric_limits<double>::infinity(), 0.0), Vec2::Zero()) == 0.25);
}

BOOST_AUTO_TEST_CASE(bad_configurations_name_the_field) {
  SupportBasePlannerConfig c = plannerConfig();
  c.max_swing_duration = 0.2;
  BOOST_TEST(test::validateThrowsNaming(c, "max_swing_duration"));
  c = plannerConfig();
  c.min_step_width = 0.5;
  BOOST_TEST(test::validateThrowsNaming(c, "min_step_width"));
  c = plannerConfig();
  c.zmp_offset_sole.x() = 1.0;
  BOOST_TEST(test::validateThrowsNaming(c, "zmp_offset_sole.x"));
  RecoveryStepConfig r;
  r.trigger_margin = -0.1;
  BOOST_TEST(test::validateThrowsNaming(r, "trigger_margin"));
  r = RecoveryStepConfig{};
  r.planner.max_step_length = 0.0;
  BOOST_TEST(test::validateThrowsNaming(r, "max_step_length"));
}

namespace {

// A standing robot on two flat soles (world frame), the CoM over their midpoint.
struct Stand {
  ReferenceContext ctx;
  WbcReferences ref;
  Stand() {
    ctx.mass = kMass;
    ctx.p_sole_world = {Vec3(0.0, 0.09, 0.0), Vec3(0.0, -0.09, 0.0)};
    ctx.normal_force = {0.5 * kMass * kG, 0.5 * kMass * kG};
    for (int k = 0; k < 2; ++k) ctx.ft_force_sole[k] = Vec3(0.0, 0.0, ctx.normal_force[k]);
    ctx.p_com_world = Vec3(0.02, 0.0, kHeight);
    ref.p_com = ctx.p_com_world;
    ref.in_contact = {true, true};
    for (int k = 0; k < 2; ++k) {
      ref.p_foot[k] = ctx.p_sole_world[k];
      ref.R_foot[k] = Mat3::Identity();
    }
    ctx.previous.valid = true;
    ctx.previous.capture_point = Vec2(0.02, 0.0);
    ctx.previous.capture_point_margin = 0.05;
  }
};

RecoveryStepConfig stepConfig() {
  RecoveryStepConfig c;
  c.enabled = true;
  c.planner = plannerConfig();
  c.gait.full_normal_force = 1500.0;
  c.gait.start_shift_duration = c.gait.unload_ramp_duration;
  c.gait.min_touchdown_fraction = 0.5;
  c.gait.contact.force_on = 30.0;
  c.gait.contact.force_off = 15.0;
  return c;
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_capture_point_outside_the_polygon_steps_the_foot_on_its_side_and_lands_it_there) {
  RecoveryStep step(stepConfig(), GlobalBody{kMass, kG}, 0.02);
  Stand s;
  step.activate(s.ctx, s.ref);
  // inside: nothing happens
  step.update(s.ctx, s.ref);
  BOOST_TEST(!step.active());
  BOOST_TEST(s.ref.in_contact[0]);
  // pushed to the left: the capture point 3 cm outside on the left
  s.ctx.previous.capture_point = Vec2(0.02, 0.22);
  s.ctx.previous.capture_point_margin = -0.03;
  s.ctx.v_com_world = Vec3(0.0, 0.05, 0.0);
  // outside, but the energy indicator does not predict a fall: the ankles and the hip hold it
  step.update(s.ctx, s.ref);
  BOOST_TEST(!step.active());
  // still leaving, and a fall predicted: a step
  s.ctx.previous.capture_point_margin = -0.035;
  s.ctx.previous.fall_predicted = true;
  const long before = poise::test::heapAllocations();
  step.update(s.ctx, s.ref);
  BOOST_TEST(step.active());
  BOOST_TEST((step.state().swing_side == FootSide::kLeft));
  BOOST_TEST(step.state().steps == 1);
  BOOST_REQUIRE(step.state().plan.valid);
  BOOST_TEST(step.state().plan.target_sole.y() > 0.09 + 0.1);  // outward, beyond the left foot
  // the CoM reference follows the fall (no pull against it): the estimate, with the LIPM's acceleration
  BOOST_TEST((s.ref.p_com.head<2>() - s.ctx.p_com_world.head<2>()).norm() < 1e-12);
  BOOST_TEST(s.ref.a_com.y() > 0.0);
  // unload, swing (the left foot's F/T reads nothing once it is off), touchdown
  bool swung = false, landed = false, lifted = false;
  for (int i = 0; i < 2000 && step.active(); ++i) {
    const RecoveryStepState& st = step.state();
    if (st.phase == GaitPhase::kSingleSupport) {
      swung = true;
      s.ctx.normal_force[0] = 0.0;
      s.ctx.ft_force_sole[0].setZero();
      // the swing foot follows its reference; at its target height it touches down
      s.ctx.p_sole_world[0] = s.ref.p_foot[0];
      lifted = lifted || s.ref.p_foot[0].z() > 0.01;
      if (lifted && s.ref.p_foot[0].z() <= 0.0 && !s.ref.in_contact[0]) {
        s.ctx.normal_force[0] = 200.0;
        s.ctx.ft_force_sole[0] = Vec3(0.0, 0.0, 200.0);
      }
      BOOST_TEST(!s.ref.in_contact[0]);
      BOOST_TEST(s.ref.in_contact[1]);
    } else if (swung) {
      landed = true;
      s.ctx.v_com_world.setZero();  // the CoM comes to rest over the landed feet: the step hands back
    }
    step.update(s.ctx, s.ref);
    BOOST_TEST(s.ref.p_com.allFinite());
  }
  BOOST_TEST(poise::test::heapAllocations() == before);
  BOOST_TEST(swung);
  BOOST_TEST(landed);
  BOOST_TEST(!step.active());
  // the new standing references: both feet in contact where the left one landed, the CoM over their midpoint
  BOOST_TEST(s.ref.in_contact[0]);
  BOOST_TEST(s.ref.in_contact[1]);
  // where the plan sent it (re-planned on the scripted CoM, which here does not move), never closer than min width
  BOOST_TEST(s.ref.p_foot[0].y() - s.ref.p_foot[1].y() >= 0.12 - 1e-9);
  BOOST_TEST(s.ref.p_foot[0].y() > 0.09);
  BOOST_TEST(std::abs(s.ref.p_com.y() - 0.5 * (s.ref.p_foot[0].y() + s.ref.p_foot[1].y())) < 1e-9);
  BOOST_TEST(s.ref.v_com.norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(a_step_that_cannot_catch_the_fall_is_not_taken) {
  RecoveryStep step(stepConfig(), GlobalBody{kMass, kG}, 0.02);
  Stand s;
  step.activate(s.ctx, s.ref);
  s.ctx.previous.capture_point = Vec2(0.02, 0.3);
  s.ctx.previous.capture_point_margin = -0.16;
  s.ctx.previous.fall_predicted = true;
  s.ctx.v_com_world = Vec3(0.0, 0.6, 0.0);  // the capture point at the touchdown beyond the widest step
  step.update(s.ctx, s.ref);
  BOOST_TEST(!step.active());
  BOOST_TEST(step.state().refused == 1);
  BOOST_TEST(step.state().steps == 0);
  BOOST_TEST(s.ref.in_contact[0]);
}

BOOST_AUTO_TEST_CASE(a_disabled_step_leaves_the_references_alone) {
  RecoveryStepConfig c = stepConfig();
  c.enabled = false;
  RecoveryStep step(c, GlobalBody{kMass, kG}, 0.02);
  Stand s;
  step.activate(s.ctx, s.ref);
  s.ctx.previous.capture_point_margin = -0.5;
  const Vec3 p = s.ref.p_com;
  step.update(s.ctx, s.ref);
  BOOST_TEST(!step.active());
  BOOST_TEST((s.ref.p_com - p).norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(a_capture_point_coming_back_does_not_step) {
  RecoveryStep step(stepConfig(), GlobalBody{kMass, kG}, 0.02);
  Stand s;
  step.activate(s.ctx, s.ref);
  s.ctx.previous.capture_point = Vec2(-0.15, 0.0);
  s.ctx.previous.capture_point_margin = -0.08;  // out, no fall predicted yet
  step.update(s.ctx, s.ref);
  BOOST_TEST(!step.active());
  s.ctx.previous.fall_predicted = true;
  s.ctx.previous.capture_point_margin = -0.06;  // the hip strategy bringing it back: the margin rising
  step.update(s.ctx, s.ref);
  BOOST_TEST(!step.active());
  s.ctx.previous.capture_point_margin = -0.07;  // leaving again: a step
  step.update(s.ctx, s.ref);
  BOOST_TEST(step.active());
}
