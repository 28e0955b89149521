// MomentumCoordination on pa45: the stage-1 ankle torque against its closed
// form, the threshold (deadzone) behaviour of stage 2, the stage-3 QP's
// momentum tracking and velocity bounds, its closed-form interior solution
// against ProxQP, the switch-off baseline, bad configuration, zero
// allocations per tick.
#define BOOST_TEST_MODULE momentum_coordination
#include <boost/test/unit_test.hpp>

#include <random>
#include <stdexcept>
#include <string>

#include "poise/common/proxqp_dense.hpp"  // before any other proxsuite header (as the library)

#include "poise/control/momentum/momentum_coordination.hpp"
#include "support/allocation_counter.hpp"
#include "support/pa45_model.hpp"

using namespace poise;
using poise::test::pa45Model;

namespace {

MomentumCoordinationConfig pa45Momentum() {
  MomentumCoordinationConfig c;
  c.joints = {"left_hip_pitch", "right_hip_pitch", "left_hip_roll", "right_hip_roll", "waist_yaw",
              "left_shoulder_pitch", "right_shoulder_pitch", "left_shoulder_roll", "right_shoulder_roll"};
  return c;
}

struct Fixture {
  const RobotModel& model = pa45Model();
  WbcConfig wbc = poise::test::pa45WbcConfig();
  FloatingBaseDynamics dyn{model};
  poise::test::Pa45Stance stance;
  WbcReferences ref;

  Fixture() {
    dyn.update(stance.q, stance.v);
    ref.p_com = dyn.comPosition();
    ref.q_posture = VecX::Zero(model.numJoints());
  }
  Vec3 o() const { return 0.5 * (dyn.contactPosition(0) + dyn.contactPosition(1)); }
};

}  // namespace

BOOST_FIXTURE_TEST_CASE(at_rest_on_reference_no_hip_strategy, Fixture) {
  MomentumCoordination mc(model, pa45Momentum(), wbc);
  mc.update(dyn, stance.v, ref);
  const auto& s = mc.state();
  BOOST_TEST(!s.hip_strategy);
  BOOST_TEST(s.tau_v.norm() < 1e-9);
  BOOST_TEST(ref.l_dot_com.norm() < 1e-9);
  BOOST_TEST((s.p_virtual_foot - o()).norm() < 1e-12);
  // the weight's static moment about o: τ_g = (c − o) × (0, 0, m g)
  const Vec3 r = dyn.comPosition() - o();
  const double mg = model.mass() * model.gravity();
  BOOST_TEST(std::abs(s.tau_static.x() - r.y() * mg) < 1e-9);
  BOOST_TEST(std::abs(s.tau_static.y() + r.x() * mg) < 1e-9);
  BOOST_TEST(s.qp_ok);
  BOOST_TEST(s.joint_velocity.cwiseAbs().maxCoeff() < 1e-6);
}

BOOST_FIXTURE_TEST_CASE(small_demand_stays_with_the_ankles, Fixture) {
  MomentumCoordination mc(model, pa45Momentum(), wbc);
  ref.p_com.x() += 0.004;  // a_des = kp · 4 mm = 0.4 m/s²: the CoP moves z·a/g = 3.5 cm back, inside the threshold
  mc.update(dyn, stance.v, ref);
  const auto& s = mc.state();
  const Vec3 r = dyn.comPosition() - o();
  const double m = model.mass();
  BOOST_TEST(std::abs(s.tau_v.y() - r.z() * m * wbc.kp_com * 0.004) < 1e-9);  // (c − o) × m a_des
  BOOST_TEST(!s.hip_strategy);
  BOOST_TEST(s.tau_hip.norm() == 0.0);
  BOOST_TEST((s.tau_ankle - s.tau_v).norm() < 1e-12);
  BOOST_TEST(ref.l_dot_com.head<2>().norm() < 1e-9);
}

BOOST_FIXTURE_TEST_CASE(large_demand_saturates_the_ankles_and_the_hips_take_the_rest, Fixture) {
  MomentumCoordinationConfig cfg = pa45Momentum();
  cfg.max_rate = 1e6;  // look at the deadzone alone here
  MomentumCoordination mc(model, cfg, wbc);
  ref.p_com.x() += 0.05;  // forward acceleration demand 5 m/s²: needs the CoP behind the heel
  mc.update(dyn, stance.v, ref);
  const auto& s = mc.state();
  BOOST_TEST(s.hip_strategy);
  // the ankle part ends exactly at the threshold (heel side: n_y = −x_lo·f_z)
  const double f_z = model.mass() * model.gravity();
  const double heel = wbc.sole.heel - wbc.cop_margin;
  const Vec3 sole_V = dyn.contactPosition(0) - o();  // feet side by side: the heel edge is at x = −heel
  const double n_hi = cfg.threshold_ratio * f_z * (heel - sole_V.x());
  BOOST_TEST(std::abs(s.threshold_hi.y() - n_hi) < 1e-9);
  BOOST_TEST(std::abs(s.tau_static.y() + s.tau_ankle.y() - n_hi) < 1e-9);
  BOOST_TEST(std::abs(s.tau_hip.y() - (s.tau_v.y() - s.tau_ankle.y())) < 1e-12);
  BOOST_TEST(s.tau_hip.y() > 0.0);
  // stage 2: the rest comes from the angular momentum, l̇_y = −τ_hip,y (torso swings back)
  BOOST_TEST(std::abs(ref.l_dot_com.y() + s.tau_hip.y()) < 1e-9);
  BOOST_TEST(std::abs(ref.l_dot_com.x()) < 1e-9);
  // backward demand: the toe side, symmetric logic
  ref.p_com.x() -= 0.10;
  mc.update(dyn, stance.v, ref);
  BOOST_TEST(mc.state().hip_strategy);
  BOOST_TEST(mc.state().tau_hip.y() < 0.0);
  BOOST_TEST(ref.l_dot_com.y() > 0.0);
}

BOOST_FIXTURE_TEST_CASE(rate_is_bounded, Fixture) {
  MomentumCoordinationConfig cfg = pa45Momentum();
  cfg.max_rate = 30.0;
  MomentumCoordination mc(model, cfg, wbc);
  ref.p_com.y() += 0.5;
  mc.update(dyn, stance.v, ref);
  BOOST_TEST(mc.state().hip_strategy);
  BOOST_TEST(ref.l_dot_com.cwiseAbs().maxCoeff() <= 30.0 + 1e-12);
  BOOST_TEST(std::abs(ref.l_dot_com.x()) == 30.0);
}

BOOST_FIXTURE_TEST_CASE(stage3_joint_velocities_carry_the_momentum_reference, Fixture) {
  MomentumCoordinationConfig cfg = pa45Momentum();
  cfg.q_posture = 1e-6;  // track the momentum nearly exactly when the bounds allow
  MomentumCoordination mc(model, cfg, wbc);
  ref.p_com.x() += 0.06;  // hip strategy, modest rate
  mc.update(dyn, stance.v, ref);
  const auto& s = mc.state();
  BOOST_TEST(s.qp_ok);
  BOOST_REQUIRE(ref.v_posture.size() == model.numJoints());
  // the angular momentum the selected joints would create at these velocities (others at rest)
  VecX v = stance.v;
  for (int i = 0; i < mc.numSelectedJoints(); ++i) v[6 + mc.selectedJoints()[i]] = s.joint_velocity[i];
  const Vec3 l_new = dyn.centroidalMomentumMatrix().bottomRows<3>() * v;
  BOOST_TEST((l_new - s.l_ref).norm() < 1e-3 * std::max(1.0, s.l_ref.norm()));
  BOOST_TEST(s.l_ref.norm() > 0.1);
  for (int i = 0; i < mc.numSelectedJoints(); ++i)
    BOOST_TEST(ref.v_posture[mc.selectedJoints()[i]] == s.joint_velocity[i]);
  // unselected joints keep their (zero) reference
  BOOST_TEST(ref.v_posture[model.jointIndex("left_knee")] == 0.0);

  // a demand beyond the velocity bounds: every bound respected, some active
  MomentumCoordinationConfig tight = cfg;
  tight.velocity_limit_fraction = 0.01;
  MomentumCoordination mt(model, tight, wbc);
  mt.update(dyn, stance.v, ref);
  BOOST_TEST(mt.state().qp_ok);
  double max_ratio = 0.0;
  for (int i = 0; i < mt.numSelectedJoints(); ++i) {
    const double bound = 0.01 * model.jointVelocityLimits()[mt.selectedJoints()[i]];
    max_ratio = std::max(max_ratio, std::abs(mt.state().joint_velocity[i]) / bound);
  }
  BOOST_TEST(max_ratio <= 1.0 + 1e-9);
  BOOST_TEST(max_ratio > 0.999);
}

BOOST_FIXTURE_TEST_CASE(switched_off_is_momentum_damping_only, Fixture) {
  MomentumCoordinationConfig cfg = pa45Momentum();
  cfg.enabled = false;
  MomentumCoordination mc(model, cfg, wbc);
  VecX v = stance.v;
  v[6 + model.jointIndex("left_shoulder_pitch")] = 2.0;  // some angular momentum
  dyn.update(stance.q, v);
  ref.p_com.x() += 0.05;
  ref.v_posture = VecX::Zero(model.numJoints());
  mc.update(dyn, v, ref);
  const Vec3 l = dyn.centroidalMomentum().tail<3>();
  BOOST_TEST(l.norm() > 0.01);
  BOOST_TEST((ref.l_dot_com + cfg.momentum_damping * l).norm() < 1e-12);
  BOOST_TEST(!mc.state().hip_strategy);
  BOOST_TEST(ref.v_posture.norm() == 0.0);
}

BOOST_FIXTURE_TEST_CASE(single_support_uses_the_stance_sole, Fixture) {
  MomentumCoordination mc(model, pa45Momentum(), wbc);
  ref.in_contact = {true, false};
  mc.update(dyn, stance.v, ref);
  BOOST_TEST((mc.state().p_virtual_foot - dyn.contactPosition(0)).norm() < 1e-12);
  // the CoM is over the middle of the feet, beyond the left sole: the static moment alone exceeds the threshold
  BOOST_TEST(mc.state().hip_strategy);
}

BOOST_AUTO_TEST_CASE(bad_configuration_names_the_field) {
  const RobotModel& model = pa45Model();
  const WbcConfig wbc = poise::test::pa45WbcConfig();
  auto message = [&](MomentumCoordinationConfig c) {
    try {
      MomentumCoordination mc(model, c, wbc);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  MomentumCoordinationConfig c = pa45Momentum();
  c.threshold_ratio = 0.0;
  BOOST_TEST(message(c).find("threshold_ratio = 0") != std::string::npos);
  c = pa45Momentum();
  c.horizon = -1.0;
  BOOST_TEST(message(c).find("horizon") != std::string::npos);
  c = pa45Momentum();
  c.joints.push_back("tail");
  BOOST_TEST(message(c).find("unknown joint 'tail'") != std::string::npos);
  c = pa45Momentum();
  c.joints.push_back("waist_yaw");
  BOOST_TEST(message(c).find("listed twice") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(interior_solution_matches_proxqp_on_random_box_qps) {
  // min ½ xᵀ(q_m AᵀA + q_n I)x + gᵀx, lo ≤ x ≤ hi: where the closed form says
  // "inside the box" it must be ProxQP's solution; where it says "a bound is
  // active" ProxQP's solution must indeed touch a bound.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int interior = 0, active = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + trial % 9;
    const double q_m = std::pow(10.0, 2.0 * u(rng)), q_n = std::pow(10.0, 2.0 * u(rng) - 1.0);
    Mat3X A(3, n);
    for (int i = 0; i < A.size(); ++i) A.data()[i] = 3.0 * u(rng);
    VecX g(n), lo(n), hi(n), x(n);
    for (int i = 0; i < n; ++i) {
      g[i] = 5.0 * u(rng);
      const double half = trial % 2 ? 0.5 + 20.0 * std::abs(u(rng)) : 0.05 + std::abs(u(rng));
      const double centre = 0.1 * u(rng);
      lo[i] = centre - half;
      hi[i] = centre + half;
    }
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> H = q_m * A.transpose() * A;
    H.diagonal().array() += q_n;
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> C =
        Eigen::MatrixXd::Identity(n, n);
    proxsuite::proxqp::dense::QP<double> qp(n, 0, n);
    qp.settings.eps_abs = 1e-10;
    qp.settings.eps_rel = 0.0;
    qp.settings.max_iter = 1000;
    qp.init(H, g, proxsuite::nullopt, proxsuite::nullopt, C, lo, hi);
    qp.solve();
    BOOST_REQUIRE(qp.results.info.status == proxsuite::proxqp::QPSolverOutput::PROXQP_SOLVED);
    const VecX& x_ref = qp.results.x;
    MatX work = H;
    const bool inside = boxQpInteriorSolution(work, g, lo, hi, x);
    BOOST_TEST_INFO("trial " << trial << " n " << n << " inside " << inside);
    // either way x is the unconstrained optimum: H x + g = 0 (to rounding)
    BOOST_TEST((H * x + g).norm() <= 1e-13 * (H.norm() * x.norm() + g.norm()));
    if (inside) {
      ++interior;
      BOOST_TEST((x - x_ref).norm() <= 1e-8 * std::max(1.0, x_ref.norm()));
    } else {
      ++active;  // the strictly convex QP's optimum then lies on a bound (to ProxQP's accuracy)
      const double touch = std::min((x_ref - lo).minCoeff(), (hi - x_ref).minCoeff());
      BOOST_TEST(touch <= 1e-5);
      BOOST_TEST((x - x_ref).norm() > 0.0);
    }
  }
  BOOST_TEST(interior > 50);  // both branches are exercised
  BOOST_TEST(active > 50);
}

BOOST_FIXTURE_TEST_CASE(update_allocates_nothing, Fixture) {
  MomentumCoordination mc(model, pa45Momentum(), wbc);
  ref.v_posture = VecX::Zero(model.numJoints());
  mc.update(dyn, stance.v, ref);  // warm-up
  const long before = poise::test::heapAllocations();
  for (int i = 0; i < 200; ++i) {
    ref.p_com.x() = dyn.comPosition().x() + 0.001 * (i % 7);  // within the deadzone: steady active set
    mc.update(dyn, stance.v, ref);
  }
  BOOST_TEST(poise::test::heapAllocations() - before == 0);
}
