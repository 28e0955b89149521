// WholeBodyQp on pa45: every constraint family active in some case and
// respected by the solution, the actuator-space ankle limits, the knee guard,
// single support, the fallback, configuration errors, zero allocations.
#define BOOST_TEST_MODULE whole_body_qp
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "poise/control/wbc/whole_body_qp.hpp"
#include "poise/dynamics/floating_base_dynamics.hpp"
#include "poise/model/robot_model.hpp"
#include "support/allocation_counter.hpp"
#include "support/pa45_model.hpp"

using namespace poise;

namespace poise {
std::ostream& operator<<(std::ostream& os, WbcStatus s) { return os << to_string(s); }
}  // namespace poise

namespace {

constexpr double kPi = 3.14159265358979323846;

const RobotModel& pa45() { return poise::test::pa45Model(); }
WbcConfig pa45Config() { return poise::test::pa45WbcConfig(); }
using Stance = poise::test::Pa45Stance;

// pa45's J_a at the nominal pose (q̇ = J_a θ̇): roll = θ_a − θ_b, pitch = (θ_a + θ_b)·2/3.
std::array<Mat2, 2> nominalAnkleJacobians() {
  Mat2 left, right;
  left << 1.0, -1.0, 2.0 / 3.0, 2.0 / 3.0;
  right << -1.0, 1.0, 2.0 / 3.0, 2.0 / 3.0;
  return {left, right};
}

struct Fixture {
  const RobotModel& model = pa45();
  FloatingBaseDynamics dyn{model};
  Stance stance;
  WbcReferences ref;
  WbcOutput out;
  std::array<Mat2, 2> Ja = nominalAnkleJacobians();

  Fixture() {
    dyn.update(stance.q, stance.v);
    ref.p_com = dyn.comPosition();
    ref.q_posture = VecX::Zero(model.numJoints());
    for (int k = 0; k < 2; ++k) {
      ref.p_foot[k] = dyn.contactPosition(k);
      ref.R_foot[k] = dyn.contactRotation(k);
    }
  }

  WbcStatus solve(WholeBodyQp& wbc) { return wbc.solve(dyn, stance.q, stance.v, ref, Ja, out); }

  /// Generalized force residual of the floating-base rows: M v̇ + h − Σ J_kᵀ w_k (first 6).
  Vec6 baseResidual() const {
    VecX gen = dyn.massMatrix() * out.v_dot + dyn.nonlinearEffects();
    for (int k = 0; k < 2; ++k) gen -= dyn.contactJacobian(k).transpose() * out.wrench[k];
    return gen.head<6>();
  }
  Vec3 soleForce(int k) const { return dyn.contactRotation(k).transpose() * out.wrench[k].head<3>(); }
  Vec3 soleTorque(int k) const { return dyn.contactRotation(k).transpose() * out.wrench[k].tail<3>(); }
  Vec2 cop(int k) const {
    const Vec3 f = soleForce(k), t = soleTorque(k);
    return Vec2(-t.y() / f.z(), t.x() / f.z());
  }
};

/// The frame the WBC poses foot k's contact constraints in: the level ground's
/// (world z, the sole's heading) or the sole's own.
Mat3 contactFrame(const Fixture& fx, const WbcConfig& c, int k) {
  const Mat3& R = fx.dyn.contactRotation(k);
  if (!c.level_ground_contacts) return R;
  return Eigen::AngleAxisd(std::atan2(R(1, 0), R(0, 0)), Vec3::UnitZ()).toRotationMatrix();
}

void checkContactConstraints(const Fixture& fx, const WbcConfig& c, int k) {
  const Mat3 R = contactFrame(fx, c, k);
  const Vec3 f = R.transpose() * fx.out.wrench[k].head<3>(), t = R.transpose() * fx.out.wrench[k].tail<3>();
  const double tol = 1e-4 * (1.0 + f.z());
  BOOST_TEST(f.z() >= c.min_normal_force - tol);
  BOOST_TEST(std::abs(f.x()) <= c.friction * (f.z() - c.friction_force_margin) + tol);
  BOOST_TEST(std::abs(f.y()) <= c.friction * (f.z() - c.friction_force_margin) + tol);
  const Vec2 p(-t.y() / f.z(), t.x() / f.z());
  BOOST_TEST(p.x() <= c.sole.toe - c.cop_margin + 1e-5);
  BOOST_TEST(p.x() >= -(c.sole.heel - c.cop_margin) - 1e-5);
  BOOST_TEST(std::abs(p.y()) <= c.sole.half_width - c.cop_margin + 1e-5);
  // contact acceleration J v̇ + J̇ v = 0
  const Vec6 acc = fx.dyn.contactJacobian(k) * fx.out.v_dot + fx.dyn.contactDrift(k);
  BOOST_TEST(acc.norm() < 1e-4);
}

}  // namespace

BOOST_AUTO_TEST_CASE(standing_double_support_balances_gravity) {
  Fixture fx;
  WholeBodyQp wbc(fx.model, pa45Config());
  BOOST_TEST(wbc.numVariables() == fx.model.nv() + 12);
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  BOOST_TEST(fx.baseResidual().norm() < 1e-4);
  const double fz = fx.soleForce(0).z() + fx.soleForce(1).z();
  BOOST_TEST(fz == fx.model.mass() * 9.81, boost::test_tools::tolerance(1e-3));
  for (int k = 0; k < 2; ++k) checkContactConstraints(fx, wbc.config(), k);
  // symmetric robot, symmetric stance: the feet share the weight
  BOOST_TEST(std::abs(fx.soleForce(0).z() - fx.soleForce(1).z()) < 1.0);
  BOOST_TEST(fx.out.tau.allFinite());
  // warm-started second tick converges in few iterations
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  BOOST_TEST(fx.out.iterations <= 10);
}

BOOST_AUTO_TEST_CASE(cop_constraint_becomes_active_under_a_forward_com_acceleration) {
  Fixture fx;
  WbcConfig c = pa45Config();
  WholeBodyQp wbc(fx.model, c);
  // LIPM: ẍ = ω²(x − p), so accelerating the CoM forward needs the CoP behind
  // it. Ask for more than the sole allows (|a| z_com / g ≫ heel): the CoP
  // constraint becomes active at the heel, and at the toe for a backward push.
  fx.ref.a_com = Vec3(6.0, 0.0, 0.0);
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  for (int k = 0; k < 2; ++k) {
    checkContactConstraints(fx, c, k);
    BOOST_TEST(fx.cop(k).x() == -(c.sole.heel - c.cop_margin), boost::test_tools::tolerance(1e-3));
  }
  fx.ref.a_com = Vec3(-6.0, 0.0, 0.0);
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  for (int k = 0; k < 2; ++k) {
    checkContactConstraints(fx, c, k);
    BOOST_TEST(fx.cop(k).x() == c.sole.toe - c.cop_margin, boost::test_tools::tolerance(1e-3));
  }
}

BOOST_AUTO_TEST_CASE(com_height_weight_stops_the_qp_buying_cop_moment_with_vertical_force) {
  // Single support, the stance foot beside the CoM and a swing leg thrown
  // forward: the CoP sits at the sole's edge, where more normal force means
  // more moment (|τ| ≤ lever · f_z). At equal CoM weights the QP lifts the
  // CoM to get it (+146 N here); a heavier vertical row keeps f_z near m g.
  const auto extraNormalForce = [](double ratio) {
    Fixture fx;
    WbcConfig c = pa45Config();
    c.com_height_weight_ratio = ratio;
    WholeBodyQp wbc(fx.model, c);
    fx.ref.in_contact[0] = false;  // single support on the right foot, the left one swinging forward
    fx.ref.p_foot[0] += Vec3(0.0, 0.0, 0.03);
    fx.ref.a_foot[0].head<3>() = Vec3(20.0, 0.0, 0.0);
    fx.ref.a_com = Vec3(1.0, 0.0, 0.0);
    BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
    checkContactConstraints(fx, c, 1);
    return fx.soleForce(1).z() - fx.model.mass() * 9.81;
  };
  const double equal = extraNormalForce(1.0), heavy = extraNormalForce(30.0);
  BOOST_TEST(equal > 50.0);  // [N] bought with a vertical CoM acceleration
  BOOST_TEST(std::abs(heavy) < 0.2 * equal);
  WbcConfig bad = pa45Config();
  bad.com_height_weight_ratio = -1.0;
  BOOST_CHECK_THROW(bad.validate(), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(friction_pyramid_becomes_active_on_a_slippery_floor) {
  Fixture fx;
  WbcConfig c = pa45Config();
  c.friction = 0.05;
  WholeBodyQp wbc(fx.model, c);
  fx.ref.a_com = Vec3(0.0, 3.0, 0.0);  // needs |Σ f_y| = m·3 > μ·m g
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  for (int k = 0; k < 2; ++k) {
    checkContactConstraints(fx, c, k);
    const Vec3 f = fx.soleForce(k);
    BOOST_TEST(std::abs(f.y()) == c.friction * (f.z() - c.friction_force_margin), boost::test_tools::tolerance(1e-3));
  }
}

BOOST_AUTO_TEST_CASE(friction_force_margin_keeps_tangential_force_off_a_lightly_loaded_foot) {
  Fixture fx;
  WbcConfig c = pa45Config();
  c.friction = 0.05;
  c.friction_force_margin = c.min_normal_force = 40.0;
  WholeBodyQp wbc(fx.model, c);
  fx.ref.a_com = Vec3(0.0, 3.0, 0.0);
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  for (int k = 0; k < 2; ++k) {
    checkContactConstraints(fx, c, k);
    const Vec3 f = fx.soleForce(k);
    BOOST_TEST(std::abs(f.y()) == c.friction * (f.z() - 40.0), boost::test_tools::tolerance(1e-3));
  }
}

BOOST_AUTO_TEST_CASE(rolled_soles_gain_nothing_from_squeezing_the_feet) {
  // Both feet rolled 5° onto their outer edges (a V), CoM asked forward past the
  // toes. Posed in the tilted sole frames, the contact constraints let a lateral
  // squeeze of the feet (f_y,left = −f_y,right, nothing moves) raise the normal
  // force the CoP and friction bounds scale with: the QP squeezes at the
  // friction limit. On the level ground's frame the squeeze buys nothing.
  const double roll = 5.0 * kPi / 180.0;
  auto squeeze = [&](bool level, double& cop_x_max) {
    Fixture fx;
    WbcConfig c = pa45Config();
    c.level_ground_contacts = level;
    WholeBodyQp wbc(fx.model, c);
    fx.stance.q[7 + fx.model.jointIndex("left_ankle_roll")] = roll;
    fx.stance.q[7 + fx.model.jointIndex("right_ankle_roll")] = -roll;
    fx.dyn.update(fx.stance.q, fx.stance.v);
    fx.ref.a_com = Vec3(-6.0, 0.0, 0.0);
    BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
    cop_x_max = 0.0;
    for (int k = 0; k < 2; ++k) {
      checkContactConstraints(fx, c, k);
      const Vec6& w = fx.out.wrench[k];
      cop_x_max = std::max(cop_x_max, -w[4] / w[2]);  // world axes: the CoP on the level ground
    }
    return 0.5 * std::abs(fx.out.wrench[0][1] - fx.out.wrench[1][1]);
  };
  double cop_level = 0.0, cop_tilted = 0.0;
  const double f_level = squeeze(true, cop_level), f_tilted = squeeze(false, cop_tilted);
  BOOST_TEST_MESSAGE("internal lateral force: level " << f_level << " N, tilted " << f_tilted << " N; CoP x "
                                                      << cop_level << " / " << cop_tilted << " m");
  const WbcConfig c = pa45Config();
  BOOST_TEST(f_level < 5.0);
  BOOST_TEST(cop_level <= c.sole.toe - c.cop_margin + 1e-4);
  BOOST_TEST(f_tilted > 50.0);
}

BOOST_AUTO_TEST_CASE(ankle_limits_are_enforced_in_actuator_space) {
  Fixture fx;
  WbcConfig c = pa45Config();
  c.ankles[0].motor_torque_max = c.ankles[1].motor_torque_max = 8.0;
  WholeBodyQp wbc(fx.model, c);
  fx.ref.a_com = Vec3(3.0, 0.0, 0.0);  // needs ankle pitch torque
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  const int roll = fx.model.jointIndex("left_ankle_roll"), pitch = fx.model.jointIndex("left_ankle_pitch");
  const Vec2 tau_q(fx.out.tau[roll], fx.out.tau[pitch]);
  const Vec2 tau_motor = fx.Ja[0].transpose() * tau_q;
  BOOST_TEST(fx.out.ankle_motor_torque[0].isApprox(tau_motor, 1e-9));
  // a motor is saturated at its own limit ...
  BOOST_TEST(tau_motor.cwiseAbs().maxCoeff() == 8.0, boost::test_tools::tolerance(1e-3));
  // ... while the pitch torque exceeds what a box of 8 N·m on the ankle joint would allow:
  // the two motors add up: τ_θ = J_aᵀ τ_q gives τ_a = τ_b = (2/3) τ_pitch at zero roll torque.
  BOOST_TEST(std::abs(tau_q[1]) > 8.0 + 1.0);
  BOOST_TEST(std::abs(tau_q[1]) <= 8.0 * 1.5 + 1e-3);  // both motors at 8 N·m: τ_pitch = 1.5·8
}

BOOST_AUTO_TEST_CASE(joint_limits_bound_the_acceleration) {
  Fixture fx;
  WbcConfig c = pa45Config();
  WholeBodyQp wbc(fx.model, c);
  const int j = fx.model.jointIndex("left_elbow");
  // elbow at its upper limit, moving towards it: the QP must decelerate it
  fx.stance.q[7 + j] = wbc.jointUpperBound()[j];
  fx.stance.v[6 + j] = 1.0;
  fx.dyn.update(fx.stance.q, fx.stance.v);
  fx.ref.q_posture[j] = 10.0;  // posture task pulls beyond the limit
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  const double T = c.limit_horizon;
  const double bound = 2.0 * (0.0 - 1.0 * T) / (T * T);
  BOOST_TEST(fx.out.v_dot[6 + j] <= bound + 1e-3);
  BOOST_TEST(fx.out.v_dot[6 + j] == bound, boost::test_tools::tolerance(1e-3));
}

BOOST_AUTO_TEST_CASE(knee_guard_is_the_exact_leg_length_bound) {
  const RobotModel& m = pa45();
  WbcConfig c = pa45Config();
  c.knee_lambda = 0.95;
  WholeBodyQp wbc(m, c);
  const int knee = m.jointIndex("left_knee");
  const double phi = wbc.jointLowerBound()[knee] + 30.0 * kPi / 180.0;
  const double leg = std::sqrt(2 * 0.36 * 0.36 + 2 * 0.36 * 0.36 * std::cos(phi));
  BOOST_TEST(leg == 0.95 * 0.72, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(wbc.jointLowerBound()[knee] > m.jointLowerLimits()[knee]);
  // λ so strict that the knee could never be in range: rejected at configure time
  c.knee_lambda = 0.05;
  BOOST_CHECK_EXCEPTION(WholeBodyQp(m, c), std::invalid_argument, [](const std::invalid_argument& e) {
    return std::string(e.what()).find("knee_lambda") != std::string::npos;
  });
}

BOOST_AUTO_TEST_CASE(single_support_carries_the_robot_on_one_foot) {
  Fixture fx;
  WbcConfig c = pa45Config();
  WholeBodyQp wbc(fx.model, c);
  fx.ref.in_contact = {true, false};
  fx.ref.p_foot[1] += Vec3(0.0, 0.0, 0.05);  // lift the right foot
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  BOOST_TEST(fx.out.wrench[1].norm() < 1e-8);  // w = 0 holds to the solver tolerance
  checkContactConstraints(fx, c, 0);
  BOOST_TEST(fx.baseResidual().norm() < 1e-4);
  // the swing foot accelerates upwards towards its target
  const Vec6 a_swing = fx.dyn.contactJacobian(1) * fx.out.v_dot + fx.dyn.contactDrift(1);
  BOOST_TEST(a_swing[2] > 1.0);
}

BOOST_AUTO_TEST_CASE(contact_force_ramp_limits_the_normal_force) {
  Fixture fx;
  WbcConfig c = pa45Config();
  WholeBodyQp wbc(fx.model, c);
  fx.ref.normal_force_scale = {1.0, 0.05};  // right foot just touching down: f_z ≤ 0.05·f_max
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  BOOST_TEST(fx.soleForce(1).z() <= 0.05 * c.max_normal_force + 1e-3);
  BOOST_TEST(fx.soleForce(1).z() == 0.05 * c.max_normal_force, boost::test_tools::tolerance(1e-3));
}

BOOST_AUTO_TEST_CASE(joint_limit_rows_that_contradict_contacts_and_torques_are_relaxed_not_dropped) {
  // Both knees rushing toward their non-singular bound: the horizon's position
  // bound demands +max_joint_acceleration of each knee with the feet held, which
  // the torque limits cannot deliver. The QP is infeasible as posed; the WBC
  // solves it again with the joint-limit rows relaxed to ±max_joint_acceleration,
  // keeping contact, friction, CoP and torque limits hard.
  Fixture fx;
  const WbcConfig c = pa45Config();
  WholeBodyQp wbc(fx.model, c);
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  for (const char* name : {"left_knee", "right_knee"}) {
    const int j = fx.model.jointIndex(name);
    fx.stance.q[7 + j] = wbc.jointLowerBound()[j] + 0.01;  // 0.01 rad from the bound,
    fx.stance.v[6 + j] = -5.0;                             // closing at 5 rad/s
  }
  fx.dyn.update(fx.stance.q, fx.stance.v);
  BOOST_TEST(fx.solve(wbc) == WbcStatus::kRelaxedLimits);
  BOOST_TEST(fx.out.relaxed_solves == 1);
  BOOST_TEST(fx.out.failures == 0);
  BOOST_TEST(fx.out.tau.allFinite());
  const VecX& tmax = fx.model.jointEffortLimits();
  for (int j = 0; j < fx.model.numJoints(); ++j) BOOST_TEST(std::abs(fx.out.tau[j]) <= tmax[j] + 1e-9);
  for (int k = 0; k < 2; ++k) checkContactConstraints(fx, c, k);
  BOOST_TEST(fx.baseResidual().norm() < 1e-4);
  for (int j = 0; j < fx.model.numJoints(); ++j)
    BOOST_TEST(std::abs(fx.out.v_dot[6 + j]) <= c.max_joint_acceleration + 1e-3);
  // back to a consistent state: the regular solve, no fallback on the way
  fx.stance = Stance{};
  fx.dyn.update(fx.stance.q, fx.stance.v);
  BOOST_TEST(fx.solve(wbc) == WbcStatus::kOk);
  BOOST_TEST(fx.out.relaxed_solves == 1);
  BOOST_TEST(fx.out.failures == 0);
  // Closing at 20 rad/s is beyond even the relaxed problem: the fallback. The
  // solver must come back cold on the next consistent tick (a failed solve
  // leaves ProxQP's proximal parameters where it drove them; kept, they made
  // every later problem "infeasible" at its first iteration).
  for (const char* name : {"left_knee", "right_knee"}) {
    const int j = fx.model.jointIndex(name);
    fx.stance.q[7 + j] = wbc.jointLowerBound()[j] + 0.01;
    fx.stance.v[6 + j] = -20.0;
  }
  fx.dyn.update(fx.stance.q, fx.stance.v);
  BOOST_TEST(fx.solve(wbc) == WbcStatus::kFallback);
  BOOST_TEST(fx.out.tau.allFinite());
  fx.stance = Stance{};
  fx.dyn.update(fx.stance.q, fx.stance.v);
  BOOST_TEST(fx.solve(wbc) == WbcStatus::kOk);
  BOOST_TEST(fx.out.failures == 1);
}

BOOST_AUTO_TEST_CASE(fallback_on_solver_failure_is_finite_and_within_limits) {
  Fixture fx;
  WholeBodyQp wbc(fx.model, pa45Config());
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  const VecX tau_ok = fx.out.tau;
  fx.ref.p_com.x() = std::numeric_limits<double>::quiet_NaN();
  BOOST_TEST(fx.solve(wbc) == WbcStatus::kFallback);
  BOOST_TEST(fx.out.failures == 1);
  BOOST_TEST(fx.out.tau.allFinite());
  // decayed previous command (the state has zero velocity, so no damping term)
  BOOST_TEST(fx.out.tau.isApprox(wbc.config().fallback_decay * tau_ok, 1e-6));
  const VecX& tmax = fx.model.jointEffortLimits();
  for (int j = 0; j < fx.model.numJoints(); ++j) BOOST_TEST(std::abs(fx.out.tau[j]) <= tmax[j]);
  // recovers on the next good tick
  fx.ref.p_com = fx.dyn.comPosition();
  BOOST_TEST(fx.solve(wbc) == WbcStatus::kOk);
  BOOST_TEST(fx.out.failures == 1);
}

// A solve cut short (here: one outer iteration from a cold start) is used if
// its residuals are within accept_residual, and falls back otherwise.
BOOST_AUTO_TEST_CASE(an_unconverged_solve_within_accept_residual_is_used) {
  WbcConfig strict = pa45Config();
  strict.max_iterations = 1;
  strict.accept_residual = strict.eps_abs;
  WbcConfig loose = strict;
  loose.accept_residual = 1e3;
  Fixture fx;
  WholeBodyQp a(fx.model, strict), b(fx.model, loose);
  fx.ref.p_com.x() += 0.01;  // a CoM error: the cold solve needs more than one iteration
  BOOST_REQUIRE(fx.solve(a) == WbcStatus::kFallback);  // the premise: one iteration does not converge
  const WbcStatus sb = fx.solve(b);
  BOOST_TEST((sb == WbcStatus::kOk || sb == WbcStatus::kRelaxedLimits));
  BOOST_TEST(fx.out.failures == 0);
  BOOST_TEST(fx.out.tau.allFinite());
  const VecX& tmax = fx.model.jointEffortLimits();
  for (int j = 0; j < fx.model.numJoints(); ++j) BOOST_TEST(std::abs(fx.out.tau[j]) <= tmax[j]);
  BOOST_TEST(fx.baseResidual().norm() < 1e-6);  // the dynamics are eliminated, exact whatever the iterate
  WbcConfig bad = pa45Config();
  bad.accept_residual = 0.5 * bad.eps_abs;
  BOOST_CHECK_THROW(WholeBodyQp(fx.model, bad), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(bad_configuration_names_the_field) {
  const RobotModel& m = pa45();
  auto expectError = [&](WbcConfig c, const std::string& field) {
    BOOST_CHECK_EXCEPTION(WholeBodyQp(m, c), std::invalid_argument, [&](const std::invalid_argument& e) {
      const bool ok = std::string(e.what()).find(field) != std::string::npos;
      if (!ok) BOOST_TEST_MESSAGE("message was: " << e.what());
      return ok;
    });
  };
  WbcConfig c = pa45Config();
  c.friction = -0.3;
  expectError(c, "WbcConfig.friction = -0.3");
  c = pa45Config();
  c.cop_margin = 0.2;
  expectError(c, "cop_margin");
  c = pa45Config();
  c.friction_force_margin = c.min_normal_force + 1.0;
  expectError(c, "friction_force_margin");
  c = pa45Config();
  c.friction_force_margin = -1.0;
  expectError(c, "friction_force_margin = -1");
  c = pa45Config();
  c.ankles[0].roll_joint = "left_ankle_rol";
  expectError(c, "left_ankle_rol");
  c = pa45Config();
  c.torso_frame = "chest";
  expectError(c, "chest");
}

BOOST_AUTO_TEST_CASE(steady_state_solve_and_fallback_do_not_allocate) {
  Fixture fx;
  WholeBodyQp wbc(fx.model, pa45Config());
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);  // first solve initializes ProxQP (allocates)
  fx.ref.in_contact = {true, false};
  fx.solve(wbc);
  fx.ref.in_contact = {true, true};
  fx.solve(wbc);
  fx.solve(wbc);
  const long before = poise::test::heapAllocations();
  for (int i = 0; i < 50; ++i) {
    fx.dyn.update(fx.stance.q, fx.stance.v);
    BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  }
  fx.ref.p_com.x() = std::numeric_limits<double>::quiet_NaN();  // the fallback path too
  BOOST_TEST(fx.solve(wbc) == WbcStatus::kFallback);
  BOOST_TEST(poise::test::heapAllocations() == before);
}

BOOST_AUTO_TEST_CASE(active_set_changes_allocate_nothing) {
  // Rows enter and leave ProxQP's factor every solve (poise/common/proxqp_dense.hpp).
  Fixture fx;
  WholeBodyQp wbc(fx.model, pa45Config());
  fx.solve(wbc);
  const long before = poise::test::heapAllocations();
  const int n = 40;
  for (int i = 0; i < n; ++i) {
    fx.ref.a_com.x() = (i % 2 ? 6.0 : -6.0);  // CoP constraints switch heel ↔ toe every tick
    fx.ref.in_contact = {true, i % 5 != 0};
    fx.dyn.update(fx.stance.q, fx.stance.v);
    fx.solve(wbc);
  }
  const long allocations = poise::test::heapAllocations() - before;
  BOOST_TEST_MESSAGE("ProxQP heap allocations over " << n << " solves with active-set changes: " << allocations);
  BOOST_TEST(allocations == 0);
}

namespace {

/// Solves `fx` with the reduced QP and checks the full-space solution x = [v̇; w_L; w_R]
/// against the full-space formulation of the same tick (WholeBodyQp::assembleFullSpace):
/// the eliminated equalities hold to 1e-6, every inequality family is respected,
/// and a cold full-space ProxQP solve gives the same solution.
void checkReducedAgainstFullSpace(Fixture& fx, const std::string& label, WbcConfig c = pa45Config()) {
  BOOST_TEST_CONTEXT(label) {
    c.eps_abs = 1e-9;  // both solves tight: compare the formulations, not the tolerances
    WholeBodyQp wbc(fx.model, c);
    BOOST_TEST(wbc.numReducedVariables() == fx.model.numJoints() + (c.foot_tilting ? 2 : 0));
    BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
    const int nv = fx.model.nv(), nj = fx.model.numJoints();
    VecX x(nv + 12);
    x << fx.out.v_dot, fx.out.wrench[0], fx.out.wrench[1];

    WbcFullSpaceQp qp;
    wbc.assembleFullSpace(fx.dyn, fx.stance.q, fx.stance.v, fx.ref, fx.Ja, qp);
    BOOST_REQUIRE(qp.A.rows() == WholeBodyQp::kNumEq);
    BOOST_REQUIRE(qp.C.rows() == wbc.numInequalities());
    // equalities: floating-base dynamics rows, contact accelerations (or w_k = 0)
    const VecX eq = qp.A * x - qp.b;
    BOOST_TEST(eq.head<6>().cwiseAbs().maxCoeff() < 1e-6);
    BOOST_TEST(eq.tail<12>().cwiseAbs().maxCoeff() < 1e-6);
    // inequality families: contact [0, 22), torque / ankle motor [22, 22 + nj), acceleration bounds
    const VecX cx = qp.C * x;
    const auto violation = [&](int r0, int n) {
      double worst = 0.0;
      for (int r = r0; r < r0 + n; ++r) {
        const double scale = 1.0 + std::min(std::abs(qp.l[r]) + std::abs(qp.u[r]), 1e4);
        worst = std::max(worst, std::max(qp.l[r] - cx[r], cx[r] - qp.u[r]) / scale);
      }
      return worst;
    };
    BOOST_TEST(violation(0, 22) < 1e-6);
    BOOST_TEST(violation(22, nj) < 1e-6);
    BOOST_TEST(violation(22 + nj, nj) < 1e-6);
    if (c.foot_tilting) BOOST_TEST(violation(22 + 2 * nj, 2) < 1e-6);

    // the old formulation's own solution (cold start, 39 variables, 18 equalities)
    VecX x_full;
    BOOST_REQUIRE(WholeBodyQp::solveFullSpace(qp, 1e-9, 1000, x_full));
    const auto cost = [&](const VecX& y) { return 0.5 * y.dot(qp.H * y) + qp.g.dot(y); };
    BOOST_TEST_MESSAGE(label << ": cost reduced " << cost(x) << " full " << cost(x_full) << ", |Δv̇|∞ "
                             << (x - x_full).head(nv).cwiseAbs().maxCoeff() << ", |Δw|∞ "
                             << (x - x_full).tail(12).cwiseAbs().maxCoeff());
    BOOST_TEST(std::abs(cost(x) - cost(x_full)) <= 1e-6 * (1.0 + std::abs(cost(x_full))));
    BOOST_TEST((x - x_full).head(nv).cwiseAbs().maxCoeff() < 1e-3);
    BOOST_TEST((x - x_full).tail(12).cwiseAbs().maxCoeff() < 1e-2);  // [N], [N·m]; w is weakly regularized
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(reduced_qp_matches_the_full_space_formulation) {
  {
    Fixture fx;  // nominal double support
    checkReducedAgainstFullSpace(fx, "double support");
  }
  {
    Fixture fx;  // moving, off-nominal state: drift terms, CoP at the heel, posture velocity reference
    for (int i = 0; i < fx.model.numJoints(); ++i) {
      fx.stance.v[6 + i] = 0.3 * std::sin(1.0 + i);
      fx.stance.q[7 + i] += 0.02 * std::cos(2.0 + i);
    }
    fx.stance.v.head<6>() << 0.05, -0.02, 0.01, 0.1, -0.05, 0.02;
    fx.dyn.update(fx.stance.q, fx.stance.v);
    fx.ref.a_com = Vec3(6.0, 0.5, 0.0);
    fx.ref.v_posture = VecX::Constant(fx.model.numJoints(), 0.2);
    checkReducedAgainstFullSpace(fx, "double support, moving, CoP at the heel");
  }
  for (int k = 0; k < 2; ++k) {
    Fixture fx;  // single support on foot 1 − k, foot k lifted
    fx.ref.in_contact[k] = false;
    fx.ref.p_foot[k] += Vec3(0.0, 0.0, 0.05);
    checkReducedAgainstFullSpace(fx, k == 0 ? "single support right" : "single support left");
  }
  {
    Fixture fx;  // no contact (flight): v̇_base follows from the base rows
    fx.ref.in_contact = {false, false};
    checkReducedAgainstFullSpace(fx, "no contact");
  }
  {
    Fixture fx;  // weak ankle motors: the actuator-space rows active
    WbcConfig c = pa45Config();
    c.ankles[0].motor_torque_max = c.ankles[1].motor_torque_max = 8.0;
    fx.ref.a_com = Vec3(3.0, 0.0, 0.0);
    checkReducedAgainstFullSpace(fx, "ankle motors saturated", c);
  }
  {
    Fixture fx;  // the CoM's vertical row weighted apart
    WbcConfig c = pa45Config();
    c.com_height_weight_ratio = 30.0;
    fx.ref.a_com = Vec3(6.0, 0.5, 0.3);
    checkReducedAgainstFullSpace(fx, "CoM height weighted apart", c);
  }
  {
    Fixture fx;  // walking's soft torso and posture (the per-tick weight factors)
    fx.ref.in_contact[0] = false;
    fx.ref.p_foot[0] += Vec3(0.05, 0.0, 0.05);
    fx.ref.R_torso = Eigen::AngleAxisd(0.1, Vec3::UnitY()).toRotationMatrix();
    fx.ref.q_posture = VecX::Constant(fx.model.numJoints(), 0.05);
    fx.ref.com_weight_scale = 3.0;
    fx.ref.torso_weight_scale = 0.03;
    fx.ref.posture_weight_scale = 0.01;
    checkReducedAgainstFullSpace(fx, "CoM, torso and posture weight factors", pa45Config());
  }
  WbcConfig tilt = pa45Config();
  tilt.foot_tilting = true;
  {
    Fixture fx;  // flat feet in a QP sized for tilting
    fx.ref.a_com = Vec3(2.0, 0.3, 0.0);
    checkReducedAgainstFullSpace(fx, "foot_tilting, both feet flat", tilt);
  }
  {
    Fixture fx;  // both feet on their toes, moving: the tilt task and the centripetal term
    fx.stance.v.head<6>() << 0.05, 0.0, 0.0, 0.0, 0.2, 0.0;
    fx.dyn.update(fx.stance.q, fx.stance.v);
    fx.ref.tilt_edge = {SoleEdge::kToe, SoleEdge::kToe};
    fx.ref.tilt_acceleration_ref = {4.0, 4.0};
    fx.ref.a_com = Vec3(3.0, 0.0, 0.0);
    checkReducedAgainstFullSpace(fx, "both feet tilting on the toe", tilt);
  }
  {
    Fixture fx;  // one foot on its heel, the other flat
    fx.ref.tilt_edge = {SoleEdge::kHeel, SoleEdge::kNone};
    fx.ref.tilt_acceleration_ref = {-3.0, 0.0};
    fx.ref.a_com = Vec3(-2.0, 0.0, 0.0);
    checkReducedAgainstFullSpace(fx, "left foot tilting on the heel", tilt);
  }
}

namespace {

/// Foot k pivots on `edge`: its edge point does not accelerate, its angular
/// acceleration is about the sole's y axis and equals out.tilt_acceleration[k],
/// the contact wrench has no moment about the edge (the CoP on the edge), and
/// the friction and normal-force rows hold.
void checkTiltingFoot(const Fixture& fx, const WbcConfig& c, int k, SoleEdge edge) {
  const Mat3& R = fx.dyn.contactRotation(k);
  const Vec3 a = R.col(1);
  const Vec3 d = R.col(0) * (edge == SoleEdge::kToe ? c.sole.toe : -c.sole.heel);
  const Vec6 acc = fx.dyn.contactJacobian(k) * fx.out.v_dot + fx.dyn.contactDrift(k);
  const Vec3 w = fx.dyn.contactJacobian(k).bottomRows<3>() * fx.stance.v;
  const Vec3 alpha = acc.tail<3>();
  const Vec3 a_edge = acc.head<3>() + alpha.cross(d) + w.cross(w.cross(d));
  BOOST_TEST(a_edge.norm() < 1e-4);
  BOOST_TEST((alpha - alpha.dot(a) * a).norm() < 1e-4);
  BOOST_TEST(alpha.dot(a) == fx.out.tilt_acceleration[k], boost::test_tools::tolerance(1e-6));
  const Vec3 f = fx.out.wrench[k].head<3>(), t = fx.out.wrench[k].tail<3>();
  const Mat3 Rc = contactFrame(fx, c, k);
  BOOST_TEST(std::abs(Rc.col(1).dot(t - d.cross(f))) < 1e-4 * (1.0 + f.norm()));  // about the contact frame's y
  const Vec3 fc = Rc.transpose() * f;
  BOOST_TEST(fc.z() >= c.min_normal_force - 1e-4);
  BOOST_TEST(std::abs(fc.x()) <= c.friction * (fc.z() - c.friction_force_margin) + 1e-4);
  BOOST_TEST(std::abs(fc.y()) <= c.friction * (fc.z() - c.friction_force_margin) + 1e-4);
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_tilting_foot_pivots_on_its_edge_with_the_cop_on_the_edge) {
  WbcConfig c = pa45Config();
  c.foot_tilting = true;
  c.w_tilt = 100.0;
  for (const SoleEdge edge : {SoleEdge::kToe, SoleEdge::kHeel}) {
    const bool toe = edge == SoleEdge::kToe;
    BOOST_TEST_CONTEXT((toe ? "toe" : "heel")) {
      Fixture fx;
      fx.stance.v.head<6>() << 0.0, 0.0, 0.0, 0.0, toe ? 0.3 : -0.3, 0.0;  // pitching onto the edge
      fx.dyn.update(fx.stance.q, fx.stance.v);
      WholeBodyQp wbc(fx.model, c);
      fx.ref.tilt_edge = {edge, edge};
      const double alpha_ref = toe ? 6.0 : -6.0;  // toe: the heel lifts (positive pitch)
      fx.ref.tilt_acceleration_ref = {alpha_ref, alpha_ref};
      fx.ref.a_com = Vec3(toe ? 3.0 : -3.0, 0.0, 0.0);
      BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
      BOOST_TEST(fx.baseResidual().norm() < 1e-4);
      for (int k = 0; k < 2; ++k) {
        checkTiltingFoot(fx, wbc.config(), k, edge);
        BOOST_TEST(std::abs(fx.out.tilt_acceleration[k] - alpha_ref) < 0.5);  // the tilt task is met
        // the CoP is on the edge: −τ_y / f_z in the sole frame is the edge's x
        BOOST_TEST(fx.cop(k).x() == (toe ? c.sole.toe : -c.sole.heel), boost::test_tools::tolerance(1e-3));
      }
    }
  }
  // flat feet in the QP sized for tilting: the solution of the flat QP, α = 0
  Fixture fx;
  fx.ref.a_com = Vec3(2.0, 0.0, 0.0);
  WholeBodyQp flat(fx.model, pa45Config()), sized(fx.model, c);
  BOOST_REQUIRE(fx.solve(flat) == WbcStatus::kOk);
  const VecX tau_flat = fx.out.tau;
  BOOST_REQUIRE(fx.solve(sized) == WbcStatus::kOk);
  BOOST_TEST((fx.out.tau - tau_flat).cwiseAbs().maxCoeff() < 1e-3);
  BOOST_TEST(fx.out.tilt_acceleration[0] == 0.0);
  // a tilt asked without foot_tilting is ignored (the foot stays flat)
  fx.ref.tilt_edge = {SoleEdge::kToe, SoleEdge::kToe};
  BOOST_REQUIRE(fx.solve(flat) == WbcStatus::kOk);
  for (int k = 0; k < 2; ++k) checkContactConstraints(fx, pa45Config(), k);
}

BOOST_AUTO_TEST_CASE(toe_contacts_of_yawed_and_rolled_feet_gain_nothing_from_squeezing) {
  // Both feet on their toes, yawed ±5° and rolled ±3° (the pose a push leaves), the CoM asked
  // back hard. Were the edge's moment row posed on the foot's own axes, roll and yaw moments would
  // enter it and an internal squeeze (f_y,left = −f_y,right) would buy CoP beyond the toe: the QP
  // took it at the friction limit. About the level contact frame's axes it buys nothing.
  WbcConfig c = pa45Config();
  c.foot_tilting = true;
  Fixture fx;
  const double yaw = 5.0 * kPi / 180.0, roll = 3.0 * kPi / 180.0;
  fx.stance.q[7 + fx.model.jointIndex("left_hip_yaw")] = yaw;
  fx.stance.q[7 + fx.model.jointIndex("right_hip_yaw")] = -yaw;
  fx.stance.q[7 + fx.model.jointIndex("left_ankle_roll")] = roll;
  fx.stance.q[7 + fx.model.jointIndex("right_ankle_roll")] = -roll;
  fx.dyn.update(fx.stance.q, fx.stance.v);
  WholeBodyQp wbc(fx.model, c);
  fx.ref.tilt_edge = {SoleEdge::kToe, SoleEdge::kToe};
  fx.ref.a_com = Vec3(-6.0, 0.0, 0.0);
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  for (int k = 0; k < 2; ++k) checkTiltingFoot(fx, c, k, SoleEdge::kToe);
  const double squeeze = 0.5 * std::abs(fx.out.wrench[0][1] - fx.out.wrench[1][1]);
  BOOST_TEST_MESSAGE("internal lateral force on the toes: " << squeeze << " N");
  BOOST_TEST(squeeze < 5.0);
}

BOOST_AUTO_TEST_CASE(the_tilt_acceleration_bounds_hold_against_the_tilt_task) {
  WbcConfig c = pa45Config();
  c.foot_tilting = true;
  c.w_tilt = 100.0;
  Fixture fx;
  WholeBodyQp wbc(fx.model, c);
  fx.ref.tilt_edge = {SoleEdge::kToe, SoleEdge::kToe};
  fx.ref.tilt_acceleration_ref = {8.0, 8.0};  // the task asks more than the bound allows
  fx.ref.tilt_acceleration_max = {2.0, 2.0};
  fx.ref.a_com = Vec3(3.0, 0.0, 0.0);
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  for (int k = 0; k < 2; ++k) {
    BOOST_TEST(fx.out.tilt_acceleration[k] <= 2.0 + 1e-5);
    BOOST_TEST(fx.out.tilt_acceleration[k] > 1.5);  // at the bound: the task pulls toward 8
    checkTiltingFoot(fx, wbc.config(), k, SoleEdge::kToe);
  }
  // lo > hi: both at their mean; the full space agrees (rows [22 + 2 nj, 24 + 2 nj))
  fx.ref.tilt_acceleration_min = {1.0, -1.0};
  fx.ref.tilt_acceleration_max = {0.0, -1.0};
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  BOOST_TEST(fx.out.tilt_acceleration[0] == 0.5, boost::test_tools::tolerance(1e-4));
  BOOST_TEST(fx.out.tilt_acceleration[1] == -1.0, boost::test_tools::tolerance(1e-4));
  fx.ref.tilt_acceleration_min = {-1e20, -1e20};
  fx.ref.tilt_acceleration_max = {2.0, 2.0};
  checkReducedAgainstFullSpace(fx, "tilting with an active bound", c);
}

BOOST_AUTO_TEST_CASE(tilting_solves_do_not_allocate) {
  WbcConfig c = pa45Config();
  c.foot_tilting = true;
  Fixture fx;
  WholeBodyQp wbc(fx.model, c);
  fx.ref.tilt_edge = {SoleEdge::kToe, SoleEdge::kToe};
  fx.ref.tilt_acceleration_ref = {3.0, 3.0};
  fx.ref.a_com = Vec3(3.0, 0.0, 0.0);
  for (int i = 0; i < 3; ++i) fx.solve(wbc);  // warm-up (first solve sizes ProxQP)
  const long before = poise::test::heapAllocations();
  for (int i = 0; i < 50; ++i) {
    fx.ref.tilt_acceleration_ref = {3.0 + 0.01 * i, 3.0};
    BOOST_TEST(fx.solve(wbc) == WbcStatus::kOk);
  }
  BOOST_TEST(poise::test::heapAllocations() == before);
}

// The per-tick factors on w_com / w_torso / w_posture (WbcReferences) solve the
// QP of the correspondingly weighted config; non-finite or negative factors are 1.
BOOST_AUTO_TEST_CASE(weight_factors_of_the_references_scale_the_com_torso_and_posture_tasks) {
  auto setUp = [](Fixture& fx) {  // single support with a torso and posture error: both tasks matter
    fx.ref.in_contact[0] = false;
    fx.ref.p_foot[0] += Vec3(0.05, 0.0, 0.05);
    fx.ref.R_torso = Eigen::AngleAxisd(0.1, Vec3::UnitY()).toRotationMatrix();
    fx.ref.q_posture = VecX::Constant(fx.model.numJoints(), 0.05);
  };
  auto solved = [&](const WbcConfig& c, double torso_scale, double posture_scale, double com_scale = 1.0) {
    Fixture fx;
    setUp(fx);
    fx.ref.a_com = Vec3(1.5, -0.5, 0.2);  // a CoM demand the other tasks share the acceleration with
    fx.ref.com_weight_scale = com_scale;
    fx.ref.torso_weight_scale = torso_scale;
    fx.ref.posture_weight_scale = posture_scale;
    fx.ref.waist_posture_weight_scale = posture_scale;  // the waist's own factor, here the same
    WholeBodyQp wbc(fx.model, c);
    BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
    return fx.out.v_dot;
  };
  WbcConfig c = pa45Config();
  c.eps_abs = 1e-9;  // compare the weightings, not the tolerances
  WbcConfig soft = c;
  soft.w_torso *= 0.03;
  soft.w_posture *= 0.01;
  const VecX stiff = solved(c, 1.0, 1.0);
  const VecX scaled = solved(c, 0.03, 0.01);
  BOOST_TEST((scaled - solved(soft, 1.0, 1.0)).norm() < 1e-5 * (1.0 + scaled.norm()));
  BOOST_TEST((scaled - stiff).norm() > 1e-2);  // the factors change the solution
  WbcConfig firm = soft;
  firm.w_com *= 3.0;
  const VecX firm_scaled = solved(c, 0.03, 0.01, 3.0);
  BOOST_TEST((firm_scaled - solved(firm, 1.0, 1.0)).norm() < 1e-5 * (1.0 + firm_scaled.norm()));
  BOOST_TEST((firm_scaled - scaled).norm() > 1e-3);
  for (double bad : {-1.0, std::nan("")})
    BOOST_TEST((solved(c, bad, bad, bad) - stiff).norm() < 1e-9 * (1.0 + stiff.norm()));
}

// The factor on the angular-momentum task (standing push recovery) solves the QP of
// the correspondingly weighted config; 0 removes the task.
BOOST_AUTO_TEST_CASE(the_angular_momentum_weight_factor_scales_the_momentum_task) {
  auto solved = [](const WbcConfig& c, double scale) {
    Fixture fx;
    fx.ref.a_com = Vec3(1.5, 0.0, 0.0);             // a push's deceleration demand beyond the ankles
    fx.ref.l_dot_com = Vec3(0.0, -20.0, 0.0);      // the task asks the momentum to resist it
    fx.ref.angular_momentum_weight_scale = scale;
    WholeBodyQp wbc(fx.model, c);
    BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
    return fx.out.v_dot;
  };
  WbcConfig c = pa45Config();
  c.eps_abs = 1e-9;
  c.w_angular_momentum = 10.0;
  WbcConfig none = c;
  none.w_angular_momentum = 0.0;
  WbcConfig tenth = c;
  tenth.w_angular_momentum = 1.0;
  const VecX full = solved(c, 1.0), off = solved(c, 0.0);
  BOOST_TEST((off - solved(none, 1.0)).norm() < 1e-5 * (1.0 + off.norm()));
  BOOST_TEST((solved(c, 0.1) - solved(tenth, 1.0)).norm() < 1e-5 * (1.0 + full.norm()));
  BOOST_TEST((off - full).norm() > 1e-2);  // the task mattered
  BOOST_TEST((solved(c, std::nan("")) - full).norm() < 1e-9 * (1.0 + full.norm()));
}

// One axis of the angular-momentum task held apart (push recovery's roll row):
// about it the task tracks l̇_ref − k L at its own weight while the rows ⊥ it keep
// the task's factor; equal factors and no damping are the plain task, and an
// axis that is not unit is none.
BOOST_AUTO_TEST_CASE(the_held_axis_of_the_angular_momentum_task_tracks_its_damped_target) {
  struct Solved {
    VecX v_dot;
    Vec3 l_dot, L;
  };
  auto solved = [](double scale, const Vec3& axis, double held_scale, double damping) {
    Fixture fx;
    // the arms swinging sideways: roll momentum for the damping to act on
    for (const char* j : {"left_shoulder_roll", "right_shoulder_roll"}) fx.stance.v[6 + fx.model.jointIndex(j)] = 3.0;
    fx.dyn.update(fx.stance.q, fx.stance.v);
    fx.ref.a_com = Vec3(1.5, 0.0, 0.0);         // a forward push's deceleration demand
    fx.ref.l_dot_com = Vec3(4.0, -20.0, 2.0);
    fx.ref.angular_momentum_weight_scale = scale;
    fx.ref.angular_momentum_held_axis = axis;
    fx.ref.angular_momentum_held_weight_scale = held_scale;
    fx.ref.angular_momentum_held_damping = damping;
    WbcConfig c = pa45Config();
    c.eps_abs = 1e-9;
    c.w_angular_momentum = 10.0;
    WholeBodyQp wbc(fx.model, c);
    BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
    const auto A = fx.dyn.centroidalMomentumMatrix().bottomRows<3>();
    return Solved{fx.out.v_dot, A * fx.out.v_dot + fx.dyn.centroidalMomentumBias().tail<3>(), A * fx.stance.v};
  };
  const Vec3 x = Vec3::UnitX();
  const Solved plain = solved(1.0, Vec3::Zero(), 1.0, 0.0), split = solved(1.0, x, 1.0, 0.0);
  BOOST_TEST((split.v_dot - plain.v_dot).norm() < 1e-5 * (1.0 + plain.v_dot.norm()));
  const Solved off = solved(0.0, Vec3::Zero(), 1.0, 0.0);
  BOOST_TEST((solved(0.0, 2.0 * x, 100.0, 5.0).v_dot - off.v_dot).norm() < 1e-9 * (1.0 + off.v_dot.norm()));
  // held at 100 × with damping 5 /s while the rest of the task is off
  const Solved held = solved(0.0, x, 100.0, 5.0);
  const double target = 4.0 - 5.0 * held.L.x();
  BOOST_TEST(std::fabs(5.0 * held.L.x()) > 1.0);  // the damping term matters
  BOOST_TEST(std::fabs(held.l_dot.x() - target) < 0.1 * std::fabs(off.l_dot.x() - target));
  BOOST_TEST(std::fabs(held.l_dot.x() - target) < 0.5);
  // the pitch row stays off: the hip strategy's momentum is not pulled to l̇_ref
  BOOST_TEST(std::fabs(held.l_dot.y() - off.l_dot.y()) < 0.1 * std::fabs(off.l_dot.y() + 20.0));
}

// The references' CoM gain factors act per axis of their own frame: with
// S = R diag(s) Rᵀ the CoM law's error terms scale by s along R's axes;
// identity and non-finite factors leave the configured law; in the QP a factor
// s·I is the same as gains scaled by s.
BOOST_AUTO_TEST_CASE(com_gain_factors_of_the_references_scale_the_com_law_per_axis) {
  const WbcConfig c = pa45Config();
  WbcReferences ref;
  ref.p_com = Vec3(0.1, -0.2, 0.8);
  ref.v_com = Vec3(0.3, 0.1, -0.05);
  ref.a_com = Vec3(0.5, -0.2, 0.1);
  const Vec3 p(0.08, -0.17, 0.81), v(0.25, 0.2, 0.0);
  const Vec3 plain = comAccelerationDemand(c, ref, p, v);
  BOOST_TEST((plain - (ref.a_com + c.kd_com * (ref.v_com - v) + c.kp_com * (ref.p_com - p))).norm() < 1e-12);
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3::UnitZ()).toRotationMatrix();
  const Vec3 s_p(0.25, 0.5, 1.0), s_d(0.3, 0.6, 1.0);
  ref.com_kp_scale = R * s_p.asDiagonal() * R.transpose();
  ref.com_kd_scale = R * s_d.asDiagonal() * R.transpose();
  const Vec3 a_heading = R.transpose() * (comAccelerationDemand(c, ref, p, v) - ref.a_com);
  const Vec3 e_p = R.transpose() * (ref.p_com - p), e_v = R.transpose() * (ref.v_com - v);
  for (int i = 0; i < 3; ++i)
    BOOST_TEST(std::fabs(a_heading[i] - (c.kp_com * s_p[i] * e_p[i] + c.kd_com * s_d[i] * e_v[i])) < 1e-12);
  ref.com_kp_scale(0, 1) = std::nan("");
  BOOST_TEST((comAccelerationDemand(c, ref, p, v) - plain).norm() < 1e-12);

  auto solved = [](const WbcConfig& cfg, double scale) {
    Fixture fx;
    fx.ref.p_com += Vec3(0.01, -0.01, 0.0);  // a CoM error for the gains to act on
    fx.ref.v_com = Vec3(0.05, 0.02, 0.0);
    fx.ref.com_kp_scale = scale * Mat3::Identity();
    fx.ref.com_kd_scale = scale * Mat3::Identity();
    WholeBodyQp wbc(fx.model, cfg);
    BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
    return fx.out.v_dot;
  };
  WbcConfig tight = c;
  tight.eps_abs = 1e-9;
  WbcConfig soft = tight;
  soft.kp_com *= 0.25;
  soft.kd_com *= 0.25;
  const VecX scaled = solved(tight, 0.25);
  BOOST_TEST((scaled - solved(soft, 1.0)).norm() < 1e-5 * (1.0 + scaled.norm()));
  BOOST_TEST((scaled - solved(tight, 1.0)).norm() > 1e-2);  // the factor changes the solution
}

BOOST_AUTO_TEST_CASE(posture_velocity_reference_enters_the_posture_task) {
  Fixture fx;
  WbcConfig c = pa45Config();
  c.w_posture = 10.0;
  WholeBodyQp wbc(fx.model, c);
  const int j = fx.model.jointIndex("left_shoulder_yaw");  // mid-range (the elbow rests at its limit)
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  const double a0 = fx.out.v_dot[6 + j];
  fx.ref.v_posture = VecX::Zero(fx.model.numJoints());
  fx.ref.v_posture[j] = 1.0;  // kd (v_ref − v) = kd at v = 0
  BOOST_REQUIRE(fx.solve(wbc) == WbcStatus::kOk);
  const double delta = fx.out.v_dot[6 + j] - a0;  // ≈ kd: the elbow barely moves the CoM
  BOOST_TEST(delta > 0.5 * c.kd_posture);
  BOOST_TEST(delta < 1.5 * c.kd_posture);
}

BOOST_AUTO_TEST_CASE(the_jerk_level_solve_meets_the_qp_where_its_limits_bind) {
  // The same tasks and limits, solved by ProxQP and by the jerk-level solve (limits as penalties): standing,
  // a lateral CoM acceleration, a contact force ramp (its f_max row binding), single support, and a forward
  // CoM acceleration beyond the soles (both heels' CoP rows binding). After a few ticks from rest the two
  // agree to the penalty's precision, and the jerk side's solve allocates nothing.
  for (int scenario = 0; scenario < 5; ++scenario) {
    Fixture fq, fj;
    WbcConfig cj = pa45Config();
    cj.solver = WbcSolver::kJerk;
    WholeBodyQp qp(fq.model, pa45Config()), jerk(fj.model, cj);
    for (Fixture* f : {&fq, &fj}) {
      if (scenario == 1) f->ref.a_com = Vec3(0.0, 0.5, 0.0);
      if (scenario == 2) f->ref.normal_force_scale = {1.0, 0.05};
      if (scenario == 3) {
        f->ref.in_contact = {true, false};
        f->ref.p_foot[1] += Vec3(0.0, 0.0, 0.05);
      }
      if (scenario == 4) f->ref.a_com = Vec3(6.0, 0.0, 0.0);
    }
    for (int tick = 0; tick < 10; ++tick) {
      BOOST_REQUIRE(fq.solve(qp) == WbcStatus::kOk);
      BOOST_REQUIRE(fj.solve(jerk) == WbcStatus::kOk);
    }
    const long before = poise::test::heapAllocations();
    BOOST_REQUIRE(fj.solve(jerk) == WbcStatus::kOk);
    BOOST_TEST(poise::test::heapAllocations() == before);
    fq.solve(qp);
    BOOST_TEST(fj.out.iterations >= 1);
    BOOST_TEST(fj.out.iterations <= cj.jerk.max_passes);
    BOOST_TEST((fj.out.v_dot - fq.out.v_dot).norm() <= 1e-4 * (1.0 + fq.out.v_dot.norm()), "scenario " << scenario);
    BOOST_TEST((fj.out.tau - fq.out.tau).norm() <= 0.05, "scenario " << scenario);
    for (int k = 0; k < 2; ++k)
      BOOST_TEST((fj.out.wrench[k] - fq.out.wrench[k]).norm() <= 0.05, "scenario " << scenario << " foot " << k);
    BOOST_TEST(fj.out.limit_violation_max < 1e-3, "scenario " << scenario);
    BOOST_TEST(fj.baseResidual().norm() < 1e-4);
    if (scenario == 2) BOOST_TEST(fj.soleForce(1).z() == 0.05 * cj.max_normal_force, boost::test_tools::tolerance(1e-4));
    if (scenario == 4)
      for (int k = 0; k < 2; ++k)
        BOOST_TEST(fj.cop(k).x() == -(cj.sole.heel - cj.cop_margin), boost::test_tools::tolerance(1e-3));
  }
  // a problem the penalties cannot meet exactly: far beyond the soles, the rows end outside by a little, the
  // torques stay within their limits (clipped), nothing is non-finite
  Fixture f;
  WbcConfig cj = pa45Config();
  cj.solver = WbcSolver::kJerk;
  WholeBodyQp jerk(f.model, cj);
  f.ref.a_com = Vec3(40.0, 25.0, 0.0);
  for (int tick = 0; tick < 5; ++tick) BOOST_REQUIRE(f.solve(jerk) == WbcStatus::kOk);
  BOOST_TEST(f.out.tau.allFinite());
  BOOST_TEST(f.out.limit_violations > 0);
  BOOST_TEST((f.out.tau.cwiseAbs() - f.model.jointEffortLimits()).maxCoeff() <= 1e-9);
}
