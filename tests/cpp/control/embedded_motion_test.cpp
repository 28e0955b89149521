// The CoM Jacobian with embedded motion (MAHRU-R §III) on pa45: the limb partition,
// the solution's sole, CoM and torso velocities against their targets and against
// finite differences of the kinematics with the embedded limbs (swing leg, a waving
// arm) moving, J_emc q̇₁ = ċ_emc (eq. 11), an arm's motion taken up by the support
// leg, bad input, and the kinematic controller's CoM loop on an ideal (kinematic)
// robot; no allocation per tick.
#define BOOST_TEST_MODULE embedded_motion
#include <boost/test/unit_test.hpp>

#include <random>
#include <stdexcept>
#include <string>

#include "poise/control/kinematic/embedded_motion_controller.hpp"
#include "poise/control/kinematic/embedded_motion_jacobian.hpp"
#include "poise/estimation/so3.hpp"
#include "support/allocation_counter.hpp"
#include "support/pa45_model.hpp"
#include "support/validation.hpp"

using namespace poise;
using poise::test::pa45Model;

namespace {

/// q ⊕ v h: the base moved by its body twist (first order: enough for central differences), joints added.
VecX integrate(const VecX& q, const VecX& v, double h) {
  VecX out = q;
  const Eigen::Quaterniond quat(q[6], q[3], q[4], q[5]);
  const Mat3 R = quat.toRotationMatrix();
  out.head<3>() += R * v.head<3>() * h;
  const Eigen::Quaterniond next(R * so3::exp(v.segment<3>(3) * h));
  out[3] = next.x();
  out[4] = next.y();
  out[5] = next.z();
  out[6] = next.w();
  out.tail(q.size() - 7) += v.tail(v.size() - 6) * h;
  return out;
}

struct Fixture {
  const RobotModel& model = pa45Model();
  std::size_t torso = model.frameId(poise::test::pa45WbcConfig().torso_frame);
  FloatingBaseDynamics dyn{model};
  VecX q;

  Fixture() {
    poise::test::Pa45Stance stance;
    q = stance.q;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.15, 0.15);
    for (int j = 0; j < model.numJoints(); ++j) q[7 + j] += u(rng);
    const Eigen::Quaterniond tilt(so3::exp(Vec3(0.05, -0.08, 0.3)));
    q[3] = tilt.x();
    q[4] = tilt.y();
    q[5] = tilt.z();
    q[6] = tilt.w();
    dyn.update(q, VecX::Zero(model.nv()));
  }

  EmbeddedMotionTask task(int base) const {
    EmbeddedMotionTask t;
    t.base_leg = base;
    t.sole_twist[static_cast<std::size_t>(1 - base)] << 0.3, -0.1, 0.2, 0.4, -0.2, 0.1;
    t.com_velocity = Vec3(0.12, -0.05, 0.03);
    t.torso_angular_velocity = Vec3(0.1, 0.2, -0.15);
    t.joint_velocity = VecX::Zero(model.numJoints());
    t.joint_velocity[model.jointIndex("left_shoulder_pitch")] = 1.5;  // a greeting wave
    t.joint_velocity[model.jointIndex("left_elbow")] = -2.0;
    t.joint_velocity[model.jointIndex("waist_yaw")] = 0.3;
    return t;
  }

  Vec3 com(const VecX& qq) const {
    FloatingBaseDynamics d(model);
    d.updateCentroidal(qq, VecX::Zero(model.nv()));
    return d.comPosition();
  }
  /// Sole k's position and torso rotation at qq (forward kinematics).
  Vec3 sole(const VecX& qq, int k) const {
    FloatingBaseDynamics d(model);
    d.updateKinematics(qq);
    return d.framePosition(model.contactFrameIds()[static_cast<std::size_t>(k)]);
  }
};

}  // namespace

BOOST_FIXTURE_TEST_CASE(partitions_pa45_into_two_legs_and_the_posture_joints, Fixture) {
  EmbeddedMotionJacobian emj(model, torso, 0.05, 0.02);
  BOOST_TEST(emj.legJoints(0).size() == 6u);
  BOOST_TEST(emj.legJoints(1).size() == 6u);
  BOOST_TEST(emj.postureJoints().size() == static_cast<std::size_t>(model.numJoints() - 12));
  for (int j : emj.legJoints(0)) BOOST_TEST(model.jointNames()[static_cast<std::size_t>(j)].rfind("left_", 0) == 0u);
  for (int j : emj.legJoints(1)) BOOST_TEST(model.jointNames()[static_cast<std::size_t>(j)].rfind("right_", 0) == 0u);
}

BOOST_FIXTURE_TEST_CASE(meets_every_target_and_the_finite_differences_agree, Fixture) {
  EmbeddedMotionJacobian emj(model, torso, 0.05, 0.02);
  for (int base = 0; base < 2; ++base) {
    const EmbeddedMotionTask t = task(base);
    VecX v = VecX::Zero(model.nv());
    BOOST_REQUIRE(emj.solve(dyn, t, v));
    // the targets through the Jacobians
    BOOST_TEST((dyn.contactJacobian(base) * v).norm() < 1e-8);
    BOOST_TEST((dyn.contactJacobian(1 - base) * v - t.sole_twist[static_cast<std::size_t>(1 - base)]).norm() < 1e-5);
    BOOST_TEST((dyn.comJacobian() * v - t.com_velocity).norm() < 1e-6);
    Mat6X J_t(6, model.nv());
    dyn.frameJacobian(torso, J_t);
    BOOST_TEST((J_t.bottomRows<3>() * v - t.torso_angular_velocity).norm() < 1e-6);
    for (int j : emj.postureJoints()) BOOST_TEST(v[6 + j] == t.joint_velocity[j]);
    // eq. 11: the CoM with the embedded motion moves with the base limb's joints alone
    VecX q1(static_cast<Eigen::Index>(emj.legJoints(base).size()));
    for (std::size_t c = 0; c < emj.legJoints(base).size(); ++c) q1[static_cast<Eigen::Index>(c)] = v[6 + emj.legJoints(base)[c]];
    BOOST_TEST((emj.comJacobian() * q1 - emj.comVelocity()).norm() < 1e-6);
    // central differences of the CoM and the soles along v, the arm and the swing leg moving
    const double h = 1e-6;
    const VecX qp = integrate(q, v, h), qm = integrate(q, v, -h);
    const Vec3 c_dot = (com(qp) - com(qm)) / (2.0 * h);
    BOOST_TEST((c_dot - t.com_velocity).norm() < 1e-5, "FD ċ " << c_dot.transpose() << " vs " << t.com_velocity.transpose());
    const Vec3 stance_dot = (sole(qp, base) - sole(qm, base)) / (2.0 * h);
    BOOST_TEST(stance_dot.norm() < 1e-5);
    const Vec3 swing_dot = (sole(qp, 1 - base) - sole(qm, 1 - base)) / (2.0 * h);
    BOOST_TEST((swing_dot - t.sole_twist[static_cast<std::size_t>(1 - base)].head<3>()).norm() < 1e-4);
  }
}

BOOST_FIXTURE_TEST_CASE(an_arm_wave_is_taken_up_by_the_support_leg, Fixture) {
  EmbeddedMotionJacobian emj(model, torso, 0.05, 0.02);
  EmbeddedMotionTask t;
  t.base_leg = 0;
  t.joint_velocity = VecX::Zero(model.numJoints());
  VecX v = VecX::Zero(model.nv());
  BOOST_REQUIRE(emj.solve(dyn, t, v));
  BOOST_TEST(v.norm() < 1e-12);  // nothing asked, nothing moves
  const int shoulder = model.jointIndex("left_shoulder_pitch");
  t.joint_velocity[shoulder] = 2.0;
  BOOST_REQUIRE(emj.solve(dyn, t, v));
  // the arm moves the CoM by C_arm q̇_arm; the support leg's joints move to cancel it
  const Vec3 arm_alone = dyn.comJacobian().col(6 + shoulder) * 2.0;
  BOOST_TEST(arm_alone.norm() > 0.01);
  BOOST_TEST((dyn.comJacobian() * v).norm() < 1e-6);
  double leg = 0.0;
  for (int j : emj.legJoints(0)) leg += std::abs(v[6 + j]);
  BOOST_TEST(leg > 0.01);
}

BOOST_FIXTURE_TEST_CASE(rejects_bad_input_and_configuration, Fixture) {
  EmbeddedMotionJacobian emj(model, torso, 0.05, 0.02);
  VecX v = VecX::Constant(model.nv(), 7.0);
  EmbeddedMotionTask t = task(0);
  t.com_velocity.x() = std::nan("");
  BOOST_TEST(!emj.solve(dyn, t, v));
  t = task(0);
  t.base_leg = 2;
  BOOST_TEST(!emj.solve(dyn, t, v));
  t = task(0);
  t.joint_velocity.resize(3);
  BOOST_TEST(!emj.solve(dyn, t, v));
  BOOST_TEST((v.array() == 7.0).all());  // untouched
  BOOST_CHECK_THROW(EmbeddedMotionJacobian(model, torso, 0.0, 0.02), std::invalid_argument);
  BOOST_CHECK_THROW(EmbeddedMotionJacobian(model, torso, 0.05, -1.0), std::invalid_argument);
  // a torso that moves with a leg cannot be held by the support leg's six rows
  BOOST_CHECK_THROW(EmbeddedMotionJacobian(model, model.frameId("left_sole"), 0.05, 0.02), std::invalid_argument);
  EmbeddedMotionConfig c;
  c.zmp_gain_scale = 4.0;
  BOOST_TEST(poise::test::validateThrowsNaming(c, "zmp_gain_scale"));
  c = EmbeddedMotionConfig{};
  c.foot_gain = -1.0;
  BOOST_TEST(poise::test::validateThrowsNaming(c, "foot_gain"));
}

BOOST_FIXTURE_TEST_CASE(the_controller_brings_an_ideal_robots_com_to_its_reference, Fixture) {
  // a kinematic robot: its configuration is the integral of the controller's v (perfect servos)
  poise::test::Pa45Stance stance;
  VecX qq = stance.q;
  FloatingBaseDynamics d(model);
  d.update(qq, VecX::Zero(model.nv()));
  const double dt = 0.001;
  EmbeddedMotionController ctl(model, EmbeddedMotionConfig{}, torso, dt);
  ctl.activate(qq.tail(model.numJoints()), d.comPosition().z() - d.contactPosition(0).z());
  WbcReferences ref;
  ref.p_com = d.comPosition() + Vec3(0.02, -0.01, -0.01);
  ref.q_posture = qq.tail(model.numJoints());
  ref.v_posture = VecX::Zero(model.numJoints());
  ref.in_contact = {true, true};
  const Vec3 sole0 = d.contactPosition(0), sole1 = d.contactPosition(1);
  EmbeddedMotionInput in;
  in.ground_z = sole0.z();
  const VecX zero = VecX::Zero(model.nv());
  long allocations = 0;
  for (int i = 0; i < 3000; ++i) {
    in.p_com = d.comPosition();
    const long before = poise::test::heapAllocations();
    const bool ok = ctl.update(d, ref, in);
    allocations += poise::test::heapAllocations() - before;
    BOOST_REQUIRE_MESSAGE(ok, "tick " << i << " c " << d.comPosition().transpose() << " v " << in.v_com.transpose());
    qq = integrate(qq, ctl.velocity(), dt);
    d.update(qq, zero);
    in.v_com = d.comJacobian() * ctl.velocity();
  }
  BOOST_TEST(allocations == 0);
  BOOST_TEST((d.comPosition() - ref.p_com).norm() < 1e-4);  // e^(−k_c t / (1 + k_v)), ≈ 3.6 /s, 3 s
  BOOST_TEST((d.contactPosition(0) - sole0).norm() < 1e-4);  // the feet did not slide
  BOOST_TEST((d.contactPosition(1) - sole1).norm() < 1e-4);
  // the references are the integral of the rates
  BOOST_TEST((ctl.jointPosition() - qq.tail(model.numJoints())).norm() < 1e-3);
  // no foot in contact: the controller refuses (the servos hold)
  ref.in_contact = {false, false};
  BOOST_TEST(!ctl.update(d, ref, in));
}
