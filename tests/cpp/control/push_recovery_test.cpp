// PushRecoveryMode and FootTiltRecovery (the standing strategies beyond the
// ankles). PushRecoveryMode: off until the capture point's margin drops below
// trigger_margin; then the level ramps to 1 over engage_time, holds while the
// margin stays low and for hold_time after it recovered, and ramps back to 0
// over release_time; the weight and CoM-gain factors are 1 + level (k − 1); disabled, a
// non-finite margin (engaged), a bad dt; the config errors name the field.
#define BOOST_TEST_MODULE push_recovery
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include "poise/control/balance/push_recovery.hpp"
#include "poise/control/balance/standing_reference.hpp"

using namespace poise;

namespace {
constexpr double kDt = 1e-3;

PushRecoveryConfig enabledConfig() {
  PushRecoveryConfig c;
  c.enabled = true;
  c.trigger_margin = 0.03;
  c.hold_time = 0.5;
  c.engage_time = 0.02;
  c.release_time = 0.2;
  return c;
}

FootTiltRecovery flatFeet() { return FootTiltRecovery(FootTiltConfig{}, WbcSole{}, 0.01, 45.0, 9.81); }

// Ticks `seconds` at this margin; returns the level after.
double run(PushRecoveryMode& mode, double margin, double seconds) {
  const int n = static_cast<int>(std::lround(seconds / kDt));
  for (int i = 0; i < n; ++i) mode.update(margin, kDt);
  return mode.level();
}
}  // namespace

BOOST_AUTO_TEST_CASE(engages_at_the_edge_holds_then_releases_slowly) {
  PushRecoveryMode mode(enabledConfig());
  BOOST_TEST(run(mode, 0.08, 1.0) == 0.0);  // standing: well inside
  BOOST_TEST(!mode.engaged());
  BOOST_TEST(run(mode, 0.01, 0.01) == 0.5, boost::test_tools::tolerance(1e-9));  // half of engage_time
  BOOST_TEST(mode.engaged());
  BOOST_TEST(run(mode, 0.01, 0.02) == 1.0);
  BOOST_TEST(mode.engagements() == 1);
  // recovered: held for hold_time, then released over release_time
  BOOST_TEST(run(mode, 0.06, 0.49) == 1.0);
  BOOST_TEST(mode.engaged());
  BOOST_TEST(run(mode, 0.06, 0.11) == 0.5, boost::test_tools::tolerance(0.02));
  BOOST_TEST(!mode.engaged());
  BOOST_TEST(run(mode, 0.06, 0.2) == 0.0);
  // a second push engages again, and the count says so
  run(mode, -0.02, 0.05);
  BOOST_TEST(mode.level() == 1.0);
  BOOST_TEST(mode.engagements() == 2);
  mode.reset();
  BOOST_TEST(mode.level() == 0.0);
  BOOST_TEST(!mode.engaged());
}

// A sagittal push (the CoM's velocity within 45° of the stance's heading, either
// way) latches its direction as the held roll axis at engagement; a sideways
// push, a standstill or the update without velocities holds none; the held
// row's factor blends like the others, its damping is level × the config's.
BOOST_AUTO_TEST_CASE(a_sagittal_push_holds_its_roll_row) {
  PushRecoveryConfig c = enabledConfig();
  c.held_roll_momentum_weight_scale = 10.0;
  c.held_roll_momentum_damping = 2.0;
  const Vec2 heading(2.0, 0.0);  // any length
  auto engage = [&](const Vec2& v_com) {
    PushRecoveryMode mode(c);
    mode.update(0.08, v_com, heading, kDt);
    BOOST_TEST(mode.heldAxis().norm() == 0.0);  // not engaged: none
    mode.update(0.01, v_com, heading, kDt);
    return mode;
  };
  PushRecoveryMode forward = engage(Vec2(0.3, 0.1));
  BOOST_TEST((forward.heldAxis() - Vec3(0.3, 0.1, 0.0).normalized()).norm() < 1e-12);
  BOOST_TEST((engage(Vec2(-0.3, 0.25)).heldAxis() - Vec3(-0.3, 0.25, 0.0).normalized()).norm() < 1e-12);
  BOOST_TEST(engage(Vec2(0.25, -0.3)).heldAxis().norm() == 0.0);  // beyond 45°: sideways
  BOOST_TEST(engage(Vec2(5e-4, 0.0)).heldAxis().norm() == 0.0);   // standstill
  // latched: the velocity later does not move it
  for (int i = 0; i < 10; ++i) forward.update(0.01, Vec2(0.0, 0.3), heading, kDt);
  BOOST_TEST((forward.heldAxis() - Vec3(0.3, 0.1, 0.0).normalized()).norm() < 1e-12);
  WbcReferences ref;
  forward.apply(ref);
  BOOST_TEST(forward.level() == 0.55, boost::test_tools::tolerance(1e-9));
  BOOST_TEST((ref.angular_momentum_held_axis - forward.heldAxis()).norm() == 0.0);
  BOOST_TEST(ref.angular_momentum_held_weight_scale == 1.0 + 0.55 * 9.0, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(ref.angular_momentum_held_damping == 0.55 * 2.0, boost::test_tools::tolerance(1e-9));
  PushRecoveryMode plain(c);
  plain.update(0.01, kDt);
  BOOST_TEST(plain.engaged());
  BOOST_TEST(plain.heldAxis().norm() == 0.0);
  plain.apply(ref);
  BOOST_TEST(ref.angular_momentum_held_axis.norm() == 0.0);
  forward.reset();
  BOOST_TEST(forward.heldAxis().norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(the_weight_factors_follow_the_level) {
  PushRecoveryConfig c = enabledConfig();
  c.torso_weight_scale = 0.01;
  c.posture_weight_scale = 0.1;
  c.angular_momentum_weight_scale = 0.0;
  c.com_weight_scale = 5.0;
  c.com_kp_scale = 0.5;
  c.com_kd_scale = 1.5;
  PushRecoveryMode mode(c);
  WbcReferences ref;
  ref.torso_weight_scale = ref.posture_weight_scale = ref.angular_momentum_weight_scale = 7.0;
  mode.apply(ref);  // off: the standing weights
  BOOST_TEST(ref.torso_weight_scale == 1.0);
  BOOST_TEST(ref.posture_weight_scale == 1.0);
  BOOST_TEST(ref.angular_momentum_weight_scale == 1.0);
  BOOST_TEST(ref.com_weight_scale == 1.0);
  BOOST_TEST((ref.com_kp_scale - Mat3::Identity()).norm() == 0.0);
  run(mode, 0.0, 0.01);  // level 0.5
  mode.apply(ref);
  BOOST_TEST(ref.torso_weight_scale == 0.505, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(ref.posture_weight_scale == 0.55, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(ref.angular_momentum_weight_scale == 0.5, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(ref.com_weight_scale == 3.0, boost::test_tools::tolerance(1e-9));
  BOOST_TEST((ref.com_kp_scale - 0.75 * Mat3::Identity()).norm() < 1e-9);
  BOOST_TEST((ref.com_kd_scale - 1.25 * Mat3::Identity()).norm() < 1e-9);
  run(mode, 0.0, 0.05);
  mode.apply(ref);
  BOOST_TEST(ref.torso_weight_scale == 0.01, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(ref.angular_momentum_weight_scale == 0.0);
}

BOOST_AUTO_TEST_CASE(disabled_bad_input_and_a_lost_margin) {
  PushRecoveryConfig off = enabledConfig();
  off.enabled = false;
  PushRecoveryMode disabled(off);
  BOOST_TEST(run(disabled, -0.1, 0.5) == 0.0);
  BOOST_TEST(disabled.engagements() == 0);
  PushRecoveryMode mode(enabledConfig());
  BOOST_TEST(run(mode, std::nan(""), 0.05) == 1.0);  // no margin: treated as at the edge
  for (double bad_dt : {0.0, -1e-3, std::nan("")}) BOOST_TEST(mode.update(0.5, bad_dt) == 1.0);
}

BOOST_AUTO_TEST_CASE(bad_config_is_refused_naming_the_field) {
  struct Case {
    void (*mutate)(PushRecoveryConfig&);
    const char* text;
  };
  const Case cases[] = {
      {[](PushRecoveryConfig& c) { c.trigger_margin = 2.0; }, "PushRecoveryConfig.trigger_margin = 2"},
      {[](PushRecoveryConfig& c) { c.hold_time = -1.0; }, "PushRecoveryConfig.hold_time = -1"},
      {[](PushRecoveryConfig& c) { c.engage_time = 0.0; }, "PushRecoveryConfig.engage_time = 0: expected in (0, 1]"},
      {[](PushRecoveryConfig& c) { c.release_time = std::nan(""); }, "PushRecoveryConfig.release_time"},
      {[](PushRecoveryConfig& c) { c.torso_weight_scale = 1.5; }, "PushRecoveryConfig.torso_weight_scale = 1.5"},
      {[](PushRecoveryConfig& c) { c.posture_weight_scale = -0.1; }, "PushRecoveryConfig.posture_weight_scale"},
      {[](PushRecoveryConfig& c) { c.angular_momentum_weight_scale = 2.0; },
       "PushRecoveryConfig.angular_momentum_weight_scale = 2"},
      {[](PushRecoveryConfig& c) { c.held_roll_momentum_weight_scale = 101.0; },
       "PushRecoveryConfig.held_roll_momentum_weight_scale = 101"},
      {[](PushRecoveryConfig& c) { c.held_roll_momentum_damping = -1.0; },
       "PushRecoveryConfig.held_roll_momentum_damping = -1"},
      {[](PushRecoveryConfig& c) { c.com_weight_scale = 0.0; }, "PushRecoveryConfig.com_weight_scale = 0"},
      {[](PushRecoveryConfig& c) { c.com_kp_scale = 5.0; }, "PushRecoveryConfig.com_kp_scale = 5"},
      {[](PushRecoveryConfig& c) { c.com_kd_scale = std::nan(""); }, "PushRecoveryConfig.com_kd_scale"},
  };
  for (const Case& k : cases) {
    PushRecoveryConfig c;
    k.mutate(c);
    std::string what;
    try {
      PushRecoveryMode m(c);
    } catch (const std::invalid_argument& e) {
      what = e.what();
    }
    BOOST_TEST(what.find(k.text) != std::string::npos, "got: " << what);
  }
}

// No recovery step (RecoveryStepConfig's default: off).
RecoveryStep noStep() { return RecoveryStep(RecoveryStepConfig{}, gmc::GlobalBody{45.0, 9.81}, 0.02); }

// StandingReference, the controller's source while standing: the hip
// strategy acts on the previous tick's capture point only once there is one,
// its weight factors reach the references, and without hold_double_support
// the contact flags follow the estimator (a foot stays in contact while the
// other is not detected either).
BOOST_AUTO_TEST_CASE(standing_reference_applies_the_hip_strategy_and_the_contact_rule) {
  StandingReference standing(enabledConfig(), flatFeet(), noStep(), /*hold_double_support=*/false);
  ReferenceContext ctx;
  ctx.dt = kDt;
  WbcReferences ref;
  standing.activate(ctx, ref);
  ctx.previous.valid = false;  // no indicators yet: a low margin is not acted on
  ctx.previous.capture_point_margin = -0.05;
  standing.update(ctx, ref);
  BOOST_TEST(standing.pushRecovery().level() == 0.0);
  BOOST_TEST(ref.torso_weight_scale == 1.0);
  ctx.previous.valid = true;
  for (int i = 0; i < 30; ++i) standing.update(ctx, ref);
  BOOST_TEST(standing.pushRecovery().level() == 1.0);
  BOOST_TEST(ref.torso_weight_scale == enabledConfig().torso_weight_scale, boost::test_tools::tolerance(1e-12));

  ref.in_contact = {true, true};
  ctx.contact_detected = {false, true};
  standing.update(ctx, ref);
  BOOST_TEST(!ref.in_contact[0]);  // lifted while the other foot holds
  BOOST_TEST(ref.in_contact[1]);
  ctx.contact_detected = {false, false};
  standing.update(ctx, ref);
  BOOST_TEST(ref.in_contact[1]);  // neither detected: the last foot in contact stays

  StandingReference held(enabledConfig(), flatFeet(), noStep(), /*hold_double_support=*/true);
  WbcReferences both;
  both.in_contact = {true, true};
  held.update(ctx, both);
  BOOST_TEST((both.in_contact[0] && both.in_contact[1]));
}

// FootTiltRecovery: a sagittal push predicted to fall (the energy verdict, or
// the capture point where a flat foot's CoP range ends) tilts both feet onto
// the edge the CoM moves toward; a sideways push does not; at the target tilt
// the tilt law leaves the virtual stopper's −K_p θ³ / I (the damping and the
// law's own add while the tilt grows) with the derived K_p; the CoM height
// reference rises with the feet and is given back flat; the CoM law stiffens
// along the heading up to the ratios at the edge; flat again once the CoM
// moves away from the edge and the tilt is below release_tilt.
namespace {
struct TiltRig {
  WbcSole sole;            // toe 0.14, heel 0.08
  double mass = 45.0;
  FootTiltConfig config;
  ReferenceContext ctx;
  TiltRig() {
    config.enabled = true;
    ctx.dt = kDt;
    ctx.p_sole_world = {Vec3(0.0, 0.1, 0.0), Vec3(0.0, -0.1, 0.0)};
    ctx.p_com_world = Vec3(0.0, 0.0, 0.8);
    ctx.previous.valid = true;
  }
  void pitch(double theta) {  // both soles pitched by θ about y (positive: heel up)
    for (auto& R : ctx.R_sole_world) R = Eigen::AngleAxisd(theta, Vec3::UnitY()).toRotationMatrix();
  }
};
}  // namespace

BOOST_AUTO_TEST_CASE(foot_tilt_engages_on_a_predicted_sagittal_fall_and_its_stoppers_bound_the_tilt) {
  TiltRig rig;
  const double cop_margin = 0.01;
  FootTiltRecovery tilt(rig.config, rig.sole, cop_margin, rig.mass, 9.81);
  const double th = rig.config.tilt_threshold;
  BOOST_TEST(tilt.stopperStiffness() == rig.mass * 9.81 * (0.14 + 0.08) / (th * th * th),
             boost::test_tools::tolerance(1e-12));
  WbcReferences ref;
  tilt.update(rig.ctx);  // no verdict: flat
  tilt.apply(ref);
  BOOST_TEST((ref.tilt_edge[0] == SoleEdge::kNone));
  rig.ctx.previous.fall_predicted = true;
  rig.ctx.previous.capture_point = Vec2(0.05, 0.4);  // beyond the outer side: not a sagittal push
  tilt.update(rig.ctx);
  BOOST_TEST((tilt.edge() == SoleEdge::kNone));
  rig.ctx.previous.capture_point = Vec2(0.3, 0.05);  // ahead of the toes
  tilt.update(rig.ctx);
  tilt.apply(ref);
  BOOST_TEST((tilt.edge() == SoleEdge::kToe));
  BOOST_TEST((ref.tilt_edge[0] == SoleEdge::kToe && ref.tilt_edge[1] == SoleEdge::kToe));
  // tilted by 10° = θ_th / 2, the target, the tilt steady: the stopper's −K_p θ³ over I = m r², r from the
  // toe edge to the CoM; the CoM height reference up by toe · sin θ
  const double theta = 10.0 * 3.14159265358979323846 / 180.0;
  rig.pitch(theta);
  tilt.update(rig.ctx);
  tilt.update(rig.ctx);
  tilt.apply(ref);
  BOOST_TEST(tilt.tilt(0) == theta, boost::test_tools::tolerance(1e-9));
  Vec3 p_edge = Vec3::Zero();
  for (int k = 0; k < 2; ++k) p_edge += 0.5 * (rig.ctx.p_sole_world[k] + rig.ctx.R_sole_world[k].col(0) * 0.14);
  const double inertia = rig.mass * (rig.ctx.p_com_world - p_edge).squaredNorm();
  const double expected = -tilt.stopperStiffness() * theta * theta * theta / inertia;
  BOOST_TEST(ref.tilt_acceleration_ref[0] == expected, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(ref.p_com.z() == 0.14 * std::sin(theta), boost::test_tools::tolerance(1e-9));
  // growing tilt (θ̇ = 0.5 rad/s from the soles' angular velocity): the law's −2 ω_t θ̇ and the damping add
  for (auto& w : rig.ctx.omega_sole_world) w = Vec3(0.0, 0.5, 0.0);
  tilt.update(rig.ctx);
  tilt.apply(ref);
  const double wt = 3.0 * std::sqrt(9.81 / (rig.ctx.p_com_world.z() - p_edge.z()));
  BOOST_TEST(ref.tilt_acceleration_ref[0] < expected - 2.0 * wt * 0.5);
  BOOST_TEST(ref.v_com.z() == 0.14 * std::cos(theta) * 0.5, boost::test_tools::tolerance(1e-9));
  for (auto& w : rig.ctx.omega_sole_world) w.setZero();
  // the CoM at the toe: the CoM law's sagittal gains at the ratios, the lateral ones unchanged
  rig.ctx.p_com_world.x() = 0.14;
  tilt.update(rig.ctx);
  WbcReferences fresh;
  tilt.apply(fresh);
  BOOST_TEST(fresh.com_kp_scale(0, 0) == rig.config.stiffness_ratio, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(fresh.com_kd_scale(0, 0) == rig.config.damping_ratio, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(fresh.com_kp_scale(1, 1) == 1.0);
  // the CoM moving back with its capture point inside, the tilt still above release_tilt: still on the toes,
  // the law now driving the feet flat
  rig.ctx.v_com_world = Vec3(-0.05, 0.0, 0.0);
  rig.ctx.previous.fall_predicted = false;
  rig.ctx.previous.capture_point_margin = 0.05;  // back inside
  for (int i = 0; i < 250; ++i) tilt.update(rig.ctx);
  tilt.apply(ref);
  BOOST_TEST((tilt.edge() == SoleEdge::kToe));
  BOOST_TEST(ref.tilt_acceleration_ref[0] < expected);  // ω_t² (0 − θ) on top of the stopper
  // below release_tilt: flat feet again, the CoM height reference given back
  rig.pitch(0.5 * rig.config.release_tilt);
  tilt.update(rig.ctx);
  tilt.apply(ref);
  BOOST_TEST((tilt.edge() == SoleEdge::kNone));
  BOOST_TEST((ref.tilt_edge[0] == SoleEdge::kNone));
  BOOST_TEST(ref.p_com.z() == 0.0);
  // the capture point where the flat foot's CoP range ends (margin < cop_margin), no energy verdict: the toes
  rig.pitch(0.0);
  rig.ctx.v_com_world.setZero();
  rig.ctx.previous.capture_point = Vec2(0.3, 0.05);
  rig.ctx.previous.capture_point_margin = 0.5 * cop_margin;
  tilt.update(rig.ctx);
  BOOST_TEST((tilt.edge() == SoleEdge::kToe));
  tilt.reset();
  // a backward push: the heel
  rig.ctx.previous.capture_point = Vec2(-0.3, 0.0);  // behind the heels
  rig.ctx.previous.fall_predicted = true;
  tilt.update(rig.ctx);
  BOOST_TEST((tilt.edge() == SoleEdge::kHeel));
  // disabled: the references untouched
  FootTiltRecovery off(FootTiltConfig{}, rig.sole, cop_margin, rig.mass, 9.81);
  off.update(rig.ctx);
  WbcReferences untouched;
  off.apply(untouched);
  BOOST_TEST((untouched.tilt_edge[0] == SoleEdge::kNone));
  BOOST_TEST(untouched.com_kp_scale.isIdentity());
  // the config's rules across fields name them
  FootTiltConfig bad;
  bad.release_tilt = 0.5;
  BOOST_CHECK_EXCEPTION(bad.validate(), std::invalid_argument, [](const std::invalid_argument& e) {
    return std::string(e.what()).find("FootTiltConfig.release_tilt = 0.5: expected < tilt_threshold") != std::string::npos;
  });
  FootTiltConfig bad_target;
  bad_target.target_tilt = 0.4;
  BOOST_CHECK_EXCEPTION(bad_target.validate(), std::invalid_argument, [](const std::invalid_argument& e) {
    return std::string(e.what()).find("FootTiltConfig.target_tilt = 0.4: expected < tilt_threshold") != std::string::npos;
  });
}
