// FloatingBaseDynamics / RobotModel / ZMP tests on a small hand-written biped
// URDF (floating pelvis + fixed torso, two 3-joint legs, fixed-joint soles,
// non-trivial inertias and CoM offsets).
//
// Where possible the reference is independent of the Pinocchio algorithm under
// test: body velocities come from central finite differences of the body
// placements along q(t) = q ⊕ t·v (Pinocchio's integrate), so the kinetic
// energy, centroidal momentum, CoM and contact Jacobians and the drift terms are
// checked against plain kinematics. M, nle and g are also checked against RNEA.
//
// The file replaces malloc/free (glibc) and the global operator new/delete with
// counting versions to assert that update() performs no heap allocation.
#define BOOST_TEST_MODULE floating_base_dynamics
#include <boost/test/unit_test.hpp>

#include "poise/dynamics/floating_base_dynamics.hpp"
#include "poise/dynamics/zmp.hpp"
#include "poise/model/robot_model.hpp"

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <new>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include "support/allocation_counter.hpp"

using poise::test::heapAllocations;

namespace {

using namespace poise;
using CRef = Eigen::Ref<const Eigen::VectorXd>;

// ---------------------------------------------------------------------------
// Test robot
// ---------------------------------------------------------------------------
// pelvis (floating) ─ torso (fixed joint, merged)
//   ├─ left_hip_y → left_hip_x → left_knee → left_shank ─ left_foot (fixed) ─ left_sole (fixed, massless)
//   └─ right_...  (not an exact mirror: different numbers on purpose)
const char* kTestUrdf = R"(<?xml version="1.0"?>
<robot name="biped_test">
  <link name="pelvis">
    <inertial><origin xyz="0.01 -0.005 0.02" rpy="0.1 0 0.2"/><mass value="6.0"/>
      <inertia ixx="0.05" ixy="0.002" ixz="-0.001" iyy="0.04" iyz="0.003" izz="0.045"/></inertial>
  </link>
  <link name="torso">
    <inertial><origin xyz="0.02 0.0 0.2" rpy="0 0.1 0"/><mass value="12.0"/>
      <inertia ixx="0.3" ixy="0.01" ixz="0.0" iyy="0.25" iyz="-0.01" izz="0.12"/></inertial>
  </link>
  <joint name="waist_fixed" type="fixed">
    <parent link="pelvis"/><child link="torso"/><origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>

  <link name="left_hip">
    <inertial><origin xyz="0.0 0.01 -0.02" rpy="0 0 0"/><mass value="1.2"/>
      <inertia ixx="0.002" ixy="0.0001" ixz="0" iyy="0.0025" iyz="0" izz="0.0018"/></inertial>
  </link>
  <joint name="left_hip_y" type="revolute">
    <parent link="pelvis"/><child link="left_hip"/><origin xyz="0 0.09 -0.08" rpy="0.05 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.0" upper="1.0" effort="120" velocity="12"/>
  </joint>
  <link name="left_thigh">
    <inertial><origin xyz="0.01 0.0 -0.15" rpy="0 0 0.1"/><mass value="4.0"/>
      <inertia ixx="0.05" ixy="0.001" ixz="0.002" iyy="0.05" iyz="-0.001" izz="0.008"/></inertial>
  </link>
  <joint name="left_hip_x" type="revolute">
    <parent link="left_hip"/><child link="left_thigh"/><origin xyz="0.0 0.02 -0.03" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.5" upper="0.8" effort="100" velocity="10"/>
  </joint>
  <link name="left_shank">
    <inertial><origin xyz="0.0 0.005 -0.17" rpy="0 0 0"/><mass value="2.5"/>
      <inertia ixx="0.03" ixy="0" ixz="0.001" iyy="0.031" iyz="0" izz="0.004"/></inertial>
  </link>
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/><child link="left_shank"/><origin xyz="0 0 -0.36" rpy="0 0.2 0"/>
    <axis xyz="0 0.6 0.8"/><limit lower="-0.1" upper="2.4" effort="150" velocity="14"/>
  </joint>
  <link name="left_foot">
    <inertial><origin xyz="0.03 0.0 -0.03" rpy="0 0 0"/><mass value="0.9"/>
      <inertia ixx="0.001" ixy="0" ixz="0.0002" iyy="0.003" iyz="0" izz="0.0035"/></inertial>
  </link>
  <joint name="left_ankle_fixed" type="fixed">
    <parent link="left_shank"/><child link="left_foot"/><origin xyz="0 0 -0.36" rpy="0 0 0"/>
  </joint>
  <link name="left_sole"/>
  <joint name="left_sole_fixed" type="fixed">
    <parent link="left_foot"/><child link="left_sole"/><origin xyz="0.02 0.0 -0.07" rpy="0 0 0"/>
  </joint>

  <link name="right_hip">
    <inertial><origin xyz="0.0 -0.012 -0.018" rpy="0 0 0"/><mass value="1.3"/>
      <inertia ixx="0.0021" ixy="-0.0001" ixz="0" iyy="0.0024" iyz="0" izz="0.0019"/></inertial>
  </link>
  <joint name="right_hip_y" type="revolute">
    <parent link="pelvis"/><child link="right_hip"/><origin xyz="0 -0.09 -0.08" rpy="-0.05 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.0" upper="1.0" effort="120" velocity="12"/>
  </joint>
  <link name="right_thigh">
    <inertial><origin xyz="0.012 0.0 -0.16" rpy="0 0 -0.1"/><mass value="4.1"/>
      <inertia ixx="0.052" ixy="-0.001" ixz="0.002" iyy="0.049" iyz="0.001" izz="0.0085"/></inertial>
  </link>
  <joint name="right_hip_x" type="revolute">
    <parent link="right_hip"/><child link="right_thigh"/><origin xyz="0.0 -0.02 -0.03" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.8" upper="0.5" effort="100" velocity="10"/>
  </joint>
  <link name="right_shank">
    <inertial><origin xyz="0.0 -0.004 -0.16" rpy="0 0 0"/><mass value="2.4"/>
      <inertia ixx="0.029" ixy="0" ixz="-0.001" iyy="0.03" iyz="0" izz="0.0042"/></inertial>
  </link>
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/><child link="right_shank"/><origin xyz="0 0 -0.36" rpy="0 0.2 0"/>
    <axis xyz="0 1 0"/><limit lower="-0.1" upper="2.4" effort="150" velocity="14"/>
  </joint>
  <link name="right_foot">
    <inertial><origin xyz="0.035 0.0 -0.028" rpy="0 0 0"/><mass value="0.95"/>
      <inertia ixx="0.0011" ixy="0" ixz="0.0002" iyy="0.0031" iyz="0" izz="0.0036"/></inertial>
  </link>
  <joint name="right_ankle_fixed" type="fixed">
    <parent link="right_shank"/><child link="right_foot"/><origin xyz="0 0 -0.36" rpy="0 0 0"/>
  </joint>
  <link name="right_sole"/>
  <joint name="right_sole_fixed" type="fixed">
    <parent link="right_foot"/><child link="right_sole"/><origin xyz="0.02 0.0 -0.07" rpy="0 0 0"/>
  </joint>
</robot>
)";

constexpr double kTestMass = 6.0 + 12.0 + (1.2 + 4.0 + 2.5 + 0.9) + (1.3 + 4.1 + 2.4 + 0.95);

RobotModelOptions testOptions() {
  RobotModelOptions o;
  o.armature = {{"left_knee", 0.05}, {"right_hip_x", 0.02}, {"left_hip_y", 0.01}};
  o.contact_frames = {"left_sole", "right_sole"};
  return o;
}

const RobotModel& testModel() {
  static const RobotModel model = RobotModel::fromUrdf(kTestUrdf, testOptions());
  return model;
}

struct State {
  VecX q, v;
};

State randomState(const RobotModel& model, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  s.q = VecX(model.nq());
  s.v = VecX(model.nv());
  for (int i = 0; i < 3; ++i) s.q[i] = 0.5 * u(rng);
  Eigen::Vector4d quat(u(rng), u(rng), u(rng), u(rng));
  quat.normalize();
  s.q.segment<4>(3) = quat;  // x, y, z, w
  for (int i = 7; i < model.nq(); ++i) s.q[i] = u(rng);
  for (int i = 0; i < model.nv(); ++i) s.v[i] = 1.5 * u(rng);
  return s;
}

VecX integrate(const RobotModel& model, const VecX& q, const VecX& v, double t) {
  VecX out(model.nq());
  const VecX dv = t * v;
  pinocchio::integrate(model.pin(), q, dv, out);
  return out;
}

double relErr(const Eigen::Ref<const MatX>& a, const Eigen::Ref<const MatX>& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

/// World angular velocity from R(t+h), R(t−h): R₊ R₋ᵀ = exp(2h [ω]×).
Vec3 angularVelocityFd(const Mat3& R_plus, const Mat3& R_minus, double h) {
  const Eigen::AngleAxisd aa(Mat3(R_plus * R_minus.transpose()));
  return aa.angle() * aa.axis() / (2.0 * h);
}

/// Per-body world CoM position, rotation (of the joint frame) and inertia
/// from plain forward kinematics.
struct BodyPoses {
  std::vector<Vec3> c;
  std::vector<Mat3> R;
};
BodyPoses bodyPoses(const RobotModel& model, const VecX& q) {
  const pinocchio::Model& pm = model.pin();
  pinocchio::Data d(pm);
  pinocchio::forwardKinematics(pm, d, CRef(q));
  BodyPoses out;
  for (int i = 0; i < pm.njoints; ++i) {
    out.c.push_back(d.oMi[i].act(pm.inertias[i].lever()));
    out.R.push_back(d.oMi[i].rotation());
  }
  return out;
}

/// Body CoM velocities and angular velocities (world) by central differences.
struct BodyVelocities {
  std::vector<Vec3> c, vc, omega;
  std::vector<Mat3> R;
};
BodyVelocities bodyVelocitiesFd(const RobotModel& model, const VecX& q, const VecX& v, double h = 1e-6) {
  const BodyPoses p0 = bodyPoses(model, q);
  const BodyPoses pp = bodyPoses(model, integrate(model, q, v, h));
  const BodyPoses pm = bodyPoses(model, integrate(model, q, v, -h));
  BodyVelocities out;
  for (std::size_t i = 0; i < p0.c.size(); ++i) {
    out.c.push_back(p0.c[i]);
    out.R.push_back(p0.R[i]);
    out.vc.push_back((pp.c[i] - pm.c[i]) / (2 * h));
    out.omega.push_back(angularVelocityFd(pp.R[i], pm.R[i], h));
  }
  return out;
}

const std::vector<unsigned> kSeeds = {1, 2, 3, 7, 42};

}  // namespace

// ---------------------------------------------------------------------------
// RobotModel
// ---------------------------------------------------------------------------
BOOST_AUTO_TEST_CASE(model_sizes_names_mass) {
  const RobotModel& m = testModel();
  BOOST_TEST(m.nq() == 13);
  BOOST_TEST(m.nv() == 12);
  BOOST_TEST(m.numJoints() == 6);
  BOOST_TEST(std::abs(m.mass() - kTestMass) < 1e-12);
  const std::vector<std::string> expected = {"left_hip_y",  "left_hip_x",  "left_knee",
                                             "right_hip_y", "right_hip_x", "right_knee"};
  BOOST_TEST(m.jointNames() == expected, boost::test_tools::per_element());
  BOOST_TEST(m.jointIndex("right_hip_x") == 4);
  BOOST_CHECK_THROW(m.jointIndex("nope"), std::invalid_argument);
  BOOST_TEST(m.contactFrames().size() == 2u);
  BOOST_TEST(m.contactFrameIds()[0] == m.frameId("left_sole"));
  BOOST_TEST(m.frameName(m.frameId("right_sole")) == "right_sole");
  BOOST_CHECK_THROW(m.frameId("nope"), std::invalid_argument);
  const VecX q0 = m.neutralConfiguration();
  BOOST_TEST(q0.size() == 13);
  BOOST_TEST(q0[6] == 1.0);
  BOOST_TEST(q0.norm() == 1.0);
  // limits from the URDF, armature from the options
  BOOST_TEST(m.jointLowerLimits()[4] == -0.8);
  BOOST_TEST(m.jointUpperLimits()[1] == 0.8);
  BOOST_TEST(m.jointVelocityLimits()[2] == 14.0);
  BOOST_TEST(m.jointEffortLimits()[0] == 120.0);
  BOOST_TEST(m.jointArmature()[2] == 0.05);
  BOOST_TEST(m.jointArmature()[3] == 0.0);
}

namespace {
std::string constructionError(const std::string& urdf, const RobotModelOptions& o) {
  try {
    (void)RobotModel::fromUrdf(urdf, o);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no exception>";
}
bool contains(const std::string& s, const std::string& sub) { return s.find(sub) != std::string::npos; }
}  // namespace

BOOST_AUTO_TEST_CASE(model_construction_errors_name_the_field) {
  RobotModelOptions o = testOptions();
  o.armature.push_back({"left_knee_x", 0.1});
  std::string e = constructionError(kTestUrdf, o);
  BOOST_TEST_INFO(e);
  BOOST_TEST(contains(e, "RobotModelOptions.armature['left_knee_x']: no such joint; joints are: left_hip_y"));

  o = testOptions();
  o.armature.push_back({"right_knee", -0.1});
  e = constructionError(kTestUrdf, o);
  BOOST_TEST_INFO(e);
  BOOST_TEST(contains(e, "RobotModelOptions.armature['right_knee']"));
  BOOST_TEST(contains(e, "-0.1"));

  o = testOptions();
  o.armature.push_back({"right_knee", std::nan("")});
  e = constructionError(kTestUrdf, o);
  BOOST_TEST(contains(e, "RobotModelOptions.armature['right_knee']"));

  o = testOptions();
  o.armature.push_back({"left_knee", 0.2});  // duplicate
  e = constructionError(kTestUrdf, o);
  BOOST_TEST(contains(e, "RobotModelOptions.armature['left_knee']: joint given twice"));

  o = testOptions();
  o.armature.push_back({"root_joint", 0.2});  // the free flyer is not an actuated joint
  e = constructionError(kTestUrdf, o);
  BOOST_TEST(contains(e, "RobotModelOptions.armature['root_joint']: no such joint"));

  o = testOptions();
  o.contact_frames.push_back("left_toe");
  e = constructionError(kTestUrdf, o);
  BOOST_TEST_INFO(e);
  BOOST_TEST(contains(e, "RobotModelOptions.contact_frames['left_toe']: no such frame"));
  BOOST_TEST(contains(e, "left_sole"));

  e = constructionError("this is not xml <<<", testOptions());
  BOOST_TEST_INFO(e);
  BOOST_TEST(contains(e, "urdf_xml"));
  e = constructionError("<robot name='x'><link name='a'/><joint></robot>", testOptions());
  BOOST_TEST_INFO(e);
  BOOST_TEST(contains(e, "urdf_xml"));

  // continuous joint: nq = 2 ≠ nv = 1 breaks the q/v index correspondence
  std::string urdf = kTestUrdf;
  const std::string rev = "<joint name=\"right_knee\" type=\"revolute\">";
  urdf.replace(urdf.find(rev), rev.size(), "<joint name=\"right_knee\" type=\"continuous\">");
  e = constructionError(urdf, testOptions());
  BOOST_TEST_INFO(e);
  BOOST_TEST(contains(e, "right_knee"));
  BOOST_TEST(contains(e, "continuous"));
}

// ---------------------------------------------------------------------------
// Joint-space dynamics
// ---------------------------------------------------------------------------
BOOST_AUTO_TEST_CASE(mass_matrix_symmetric_pd_and_rnea_identities) {
  const RobotModel& m = testModel();
  FloatingBaseDynamics dyn(m);
  pinocchio::Data data(m.pin());
  const VecX zero = VecX::Zero(m.nv());
  for (unsigned seed : kSeeds) {
    const State s = randomState(m, seed);
    dyn.update(s.q, s.v);
    const MatX& M = dyn.massMatrix();
    BOOST_TEST((M - M.transpose()).norm() == 0.0);
    Eigen::SelfAdjointEigenSolver<MatX> es(M);
    BOOST_TEST(es.eigenvalues().minCoeff() > 0.0);

    const VecX g = pinocchio::rnea(m.pin(), data, CRef(s.q), CRef(zero), CRef(zero));
    BOOST_TEST(relErr(dyn.gravityTorque(), g) < 1e-12);
    const VecX nle = pinocchio::rnea(m.pin(), data, CRef(s.q), CRef(s.v), CRef(zero));
    BOOST_TEST(relErr(dyn.nonlinearEffects(), nle) < 1e-12);
    std::mt19937 rng(seed + 100);
    std::normal_distribution<double> n01;
    for (int trial = 0; trial < 3; ++trial) {
      VecX a(m.nv());
      for (int i = 0; i < m.nv(); ++i) a[i] = n01(rng);
      const VecX tau = pinocchio::rnea(m.pin(), data, CRef(s.q), CRef(zero), CRef(a));
      BOOST_TEST(relErr(M * a, tau - g) < 1e-12);
    }
  }
}

BOOST_AUTO_TEST_CASE(kinetic_energy_matches_sum_over_bodies) {
  // ½ vᵀ M v = Σ_i ½ (m_i |v_ci|² + ω_iᵀ I_ci ω_i) + ½ Σ_j armature_j q̇_j²,
  // body velocities by finite differences of the body placements.
  const RobotModel& m = testModel();
  FloatingBaseDynamics dyn(m);
  const auto& inertias = m.pin().inertias;
  for (unsigned seed : kSeeds) {
    const State s = randomState(m, seed);
    dyn.update(s.q, s.v);
    const double T_model = 0.5 * s.v.dot(dyn.massMatrix() * s.v);
    const BodyVelocities bv = bodyVelocitiesFd(m, s.q, s.v);
    double T = 0.0;
    for (std::size_t i = 1; i < bv.c.size(); ++i) {
      const Mat3 I_world = bv.R[i] * inertias[i].inertia().matrix() * bv.R[i].transpose();
      T += 0.5 * (inertias[i].mass() * bv.vc[i].squaredNorm() + bv.omega[i].dot(I_world * bv.omega[i]));
    }
    for (int j = 0; j < m.numJoints(); ++j) T += 0.5 * m.jointArmature()[j] * s.v[6 + j] * s.v[6 + j];
    BOOST_TEST_INFO("seed " << seed << " T_model " << T_model << " T_fd " << T);
    BOOST_TEST(std::abs(T_model - T) / T < 1e-7);
  }
}

BOOST_AUTO_TEST_CASE(gravity_torque_is_weight_through_com_jacobian) {
  // V = m g z_com  ⇒  g(q) = m g J_com,zᵀ
  const RobotModel& m = testModel();
  FloatingBaseDynamics dyn(m);
  for (unsigned seed : kSeeds) {
    const State s = randomState(m, seed);
    dyn.update(s.q, s.v);
    const VecX expected = m.mass() * m.gravity() * dyn.comJacobian().row(2).transpose();
    BOOST_TEST(relErr(dyn.gravityTorque(), expected) < 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(armature_on_the_mass_matrix_diagonal) {
  RobotModelOptions bare = testOptions();
  bare.armature.clear();
  const RobotModel m0 = RobotModel::fromUrdf(kTestUrdf, bare);
  const RobotModel& m1 = testModel();
  FloatingBaseDynamics d0(m0), d1(m1);
  const State s = randomState(m1, 5);
  d0.update(s.q, s.v);
  d1.update(s.q, s.v);
  MatX expected = MatX::Zero(m1.nv(), m1.nv());
  expected(6 + m1.jointIndex("left_knee"), 6 + m1.jointIndex("left_knee")) = 0.05;
  expected(6 + m1.jointIndex("right_hip_x"), 6 + m1.jointIndex("right_hip_x")) = 0.02;
  expected(6 + m1.jointIndex("left_hip_y"), 6 + m1.jointIndex("left_hip_y")) = 0.01;
  BOOST_TEST((d1.massMatrix() - d0.massMatrix() - expected).norm() < 1e-14);
  // armature is a rotor inertia: no effect on bias forces, CoM or momentum
  BOOST_TEST((d1.nonlinearEffects() - d0.nonlinearEffects()).norm() < 1e-12);
  BOOST_TEST((d1.centroidalMomentumMatrix() - d0.centroidalMomentumMatrix()).norm() < 1e-14);
}

// ---------------------------------------------------------------------------
// Centre of mass and centroidal momentum
// ---------------------------------------------------------------------------
BOOST_AUTO_TEST_CASE(com_position_velocity_and_jacobian) {
  const RobotModel& m = testModel();
  FloatingBaseDynamics dyn(m);
  const auto& inertias = m.pin().inertias;
  const double h = 1e-6;
  for (unsigned seed : kSeeds) {
    const State s = randomState(m, seed);
    // CoM position = Σ m_i c_i / m
    const BodyPoses bp = bodyPoses(m, s.q);
    Vec3 com = Vec3::Zero();
    for (std::size_t i = 1; i < bp.c.size(); ++i) com += inertias[i].mass() * bp.c[i];
    com /= m.mass();
    // ṗ_com by finite differences along v
    dyn.update(integrate(m, s.q, s.v, h), s.v);
    const Vec3 p_plus = dyn.comPosition();
    dyn.update(integrate(m, s.q, s.v, -h), s.v);
    const Vec3 p_minus = dyn.comPosition();
    const Vec3 vcom_fd = (p_plus - p_minus) / (2 * h);

    dyn.update(s.q, s.v);
    BOOST_TEST((dyn.comPosition() - com).norm() < 1e-12);
    BOOST_TEST((dyn.comJacobian() * s.v - vcom_fd).norm() / vcom_fd.norm() < 1e-7);
    BOOST_TEST((dyn.comVelocity() - dyn.comJacobian() * s.v).norm() < 1e-12);
    // also column by column (each generalized velocity direction)
    double worst = 0.0;
    for (int j = 0; j < m.nv(); ++j) {
      const VecX e = VecX::Unit(m.nv(), j);
      dyn.update(integrate(m, s.q, e, h), e);
      const Vec3 pp = dyn.comPosition();
      dyn.update(integrate(m, s.q, e, -h), e);
      const Vec3 pm = dyn.comPosition();
      dyn.update(s.q, s.v);
      worst = std::max(worst, (dyn.comJacobian().col(j) - (pp - pm) / (2 * h)).norm());
    }
    BOOST_TEST(worst < 1e-8);
  }
}

BOOST_AUTO_TEST_CASE(centroidal_momentum_matches_sum_over_bodies) {
  // h_G = [Σ m_i v_ci ; Σ (c_i − c) × m_i v_ci + I_i ω_i], world axes, about the CoM.
  const RobotModel& m = testModel();
  FloatingBaseDynamics dyn(m);
  const auto& inertias = m.pin().inertias;
  for (unsigned seed : kSeeds) {
    const State s = randomState(m, seed);
    dyn.update(s.q, s.v);
    const BodyVelocities bv = bodyVelocitiesFd(m, s.q, s.v);
    const Vec3 com = dyn.comPosition();
    Vec3 lin = Vec3::Zero(), ang = Vec3::Zero();
    for (std::size_t i = 1; i < bv.c.size(); ++i) {
      const double mi = inertias[i].mass();
      const Mat3 I_world = bv.R[i] * inertias[i].inertia().matrix() * bv.R[i].transpose();
      lin += mi * bv.vc[i];
      ang += (bv.c[i] - com).cross(mi * bv.vc[i]) + I_world * bv.omega[i];
    }
    Vec6 h_ref;
    h_ref << lin, ang;
    BOOST_TEST_INFO("seed " << seed);
    BOOST_TEST((dyn.centroidalMomentum() - h_ref).norm() / h_ref.norm() < 1e-7);
    BOOST_TEST((dyn.centroidalMomentumMatrix() * s.v - dyn.centroidalMomentum()).norm() < 1e-12);
    BOOST_TEST((dyn.centroidalMomentum().head<3>() - m.mass() * dyn.comVelocity()).norm() < 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(centroidal_bias_matches_finite_differences) {
  // Ȧ_G v = d/dt (A_G(q(t)) v) at constant v.
  const RobotModel& m = testModel();
  FloatingBaseDynamics dyn(m);
  const double h = 1e-6;
  for (unsigned seed : kSeeds) {
    const State s = randomState(m, seed);
    dyn.update(integrate(m, s.q, s.v, h), s.v);
    const Vec6 hp = dyn.centroidalMomentumMatrix() * s.v;
    dyn.update(integrate(m, s.q, s.v, -h), s.v);
    const Vec6 hm = dyn.centroidalMomentumMatrix() * s.v;
    const Vec6 fd = (hp - hm) / (2 * h);
    dyn.update(s.q, s.v);
    BOOST_TEST_INFO("seed " << seed << " bias " << dyn.centroidalMomentumBias().transpose() << " fd "
                            << fd.transpose());
    BOOST_TEST((dyn.centroidalMomentumBias() - fd).norm() / std::max(1.0, fd.norm()) < 1e-6);
  }
}

BOOST_AUTO_TEST_CASE(update_centroidal_matches_update) {
  // The same quantities by different Pinocchio algorithms (update(): crba in
  // the WORLD convention and the RNEA; updateCentroidal(): the centroidal map
  // and its time variation): equal to rounding.
  const RobotModel& m = testModel();
  FloatingBaseDynamics a(m), b(m);
  const State s = randomState(m, 11);
  a.update(s.q, s.v);
  b.updateCentroidal(s.q, s.v);
  const auto close = [](const auto& x, const auto& y) { return (x - y).norm() <= 1e-12 * std::max(1.0, y.norm()); };
  BOOST_TEST(close(a.centroidalMomentumMatrix(), b.centroidalMomentumMatrix()));
  BOOST_TEST(close(a.centroidalMomentum(), b.centroidalMomentum()));
  BOOST_TEST(close(a.centroidalMomentumBias(), b.centroidalMomentumBias()));
  BOOST_TEST(close(a.comPosition(), b.comPosition()));
  BOOST_TEST(close(a.comVelocity(), b.comVelocity()));
  BOOST_TEST(close(a.comJacobian(), b.comJacobian()));
}

// ---------------------------------------------------------------------------
// Contact frames
// ---------------------------------------------------------------------------
BOOST_AUTO_TEST_CASE(contact_jacobian_and_placement_match_finite_differences) {
  const RobotModel& m = testModel();
  FloatingBaseDynamics dyn(m);
  const double h = 1e-6;
  for (unsigned seed : kSeeds) {
    const State s = randomState(m, seed);
    for (int k = 0; k < 2; ++k) {
      dyn.update(integrate(m, s.q, s.v, h), s.v);
      const Vec3 pp = dyn.contactPosition(k);
      const Mat3 Rp = dyn.contactRotation(k);
      dyn.update(integrate(m, s.q, s.v, -h), s.v);
      const Vec3 pm = dyn.contactPosition(k);
      const Mat3 Rm = dyn.contactRotation(k);
      Vec6 fd;
      fd << (pp - pm) / (2 * h), angularVelocityFd(Rp, Rm, h);
      dyn.update(s.q, s.v);
      const Vec6 Jv = dyn.contactJacobian(k) * s.v;
      BOOST_TEST_INFO("seed " << seed << " k " << k);
      BOOST_TEST((Jv - fd).norm() / fd.norm() < 1e-7);
      // placement equals the generic frame accessor and is a rotation
      const std::size_t fid = m.contactFrameIds()[static_cast<std::size_t>(k)];
      BOOST_TEST((dyn.contactPosition(k) - dyn.framePosition(fid)).norm() == 0.0);
      BOOST_TEST((dyn.contactRotation(k) - dyn.frameRotation(fid)).norm() == 0.0);
      BOOST_TEST((dyn.contactRotation(k).transpose() * dyn.contactRotation(k) - Mat3::Identity()).norm() < 1e-12);
    }
    // the left sole does not depend on the right leg joints and vice versa
    BOOST_TEST(dyn.contactJacobian(0).rightCols<3>().norm() == 0.0);
    BOOST_TEST(dyn.contactJacobian(1).middleCols<3>(6).norm() == 0.0);
  }
}

BOOST_AUTO_TEST_CASE(contact_drift_matches_finite_differences) {
  // J̇ v = d/dt (J(q(t)) v) at constant v: [p̈ ; ω̇] of the frame origin, world axes.
  const RobotModel& m = testModel();
  FloatingBaseDynamics dyn(m);
  const double h = 1e-6;
  for (unsigned seed : kSeeds) {
    const State s = randomState(m, seed);
    for (int k = 0; k < 2; ++k) {
      dyn.update(integrate(m, s.q, s.v, h), s.v);
      const Vec6 jp = dyn.contactJacobian(k) * s.v;
      dyn.update(integrate(m, s.q, s.v, -h), s.v);
      const Vec6 jm = dyn.contactJacobian(k) * s.v;
      const Vec6 fd = (jp - jm) / (2 * h);
      dyn.update(s.q, s.v);
      BOOST_TEST_INFO("seed " << seed << " k " << k << " drift " << dyn.contactDrift(k).transpose() << " fd "
                              << fd.transpose());
      BOOST_TEST((dyn.contactDrift(k) - fd).norm() / std::max(1.0, fd.norm()) < 1e-6);
    }
  }
}

// ---------------------------------------------------------------------------
// RT-safety
// ---------------------------------------------------------------------------
BOOST_AUTO_TEST_CASE(update_does_not_allocate) {
  const RobotModel& m = testModel();
  FloatingBaseDynamics dyn(m);
  const State s1 = randomState(m, 21), s2 = randomState(m, 22);
  dyn.update(s1.q, s1.v);  // warm-up
  const long allocs0 = heapAllocations();
  dyn.update(s2.q, s2.v);
  dyn.update(s1.q, s1.v);
  dyn.updateCentroidal(s2.q, s2.v);
  ContactWrench w[2];
  w[0].force_world = Vec3(0, 0, 100);
  w[1].force_world = Vec3(0, 0, 200);
  Vec3 zmp;
  Vec2 cop;
  const bool ok = zmpFromWrenches(w, 2, 0.0, zmp) && copFromSensorWrench(Vec3(0, 0, 0.05), w[0].force_world,
                                                                         Vec3::Zero(), cop);
  const long allocs1 = heapAllocations();
  BOOST_TEST(ok);
  BOOST_TEST(allocs1 - allocs0 == 0);
  // the counters do count (guards against a silently inactive interposition)
  { VecX tmp = VecX::Ones(100); BOOST_TEST(tmp.sum() == 100.0); }
  BOOST_TEST(heapAllocations() > allocs1);
  const long allocs2 = heapAllocations();
  { auto p = std::make_unique<double>(1.0); BOOST_TEST(*p == 1.0); }
  BOOST_TEST(heapAllocations() > allocs2);
}

// ---------------------------------------------------------------------------
// ZMP / CoP
// ---------------------------------------------------------------------------
BOOST_AUTO_TEST_CASE(zmp_single_force_is_its_application_point) {
  ContactWrench w;
  w.p_world = Vec3(0.3, -0.2, 0.0);
  w.force_world = Vec3(5.0, -3.0, 400.0);  // tangential component too: the point lies on z = 0
  Vec3 zmp = Vec3::Constant(99);
  BOOST_TEST(zmpFromWrenches(&w, 1, 0.0, zmp));
  BOOST_TEST((zmp - w.p_world).norm() < 1e-14);
  // a vertical force applied above the plane projects straight down
  w.p_world = Vec3(0.3, -0.2, 0.1);
  w.force_world = Vec3(0.0, 0.0, 400.0);
  BOOST_TEST(zmpFromWrenches(&w, 1, 0.0, zmp));
  BOOST_TEST((zmp - Vec3(0.3, -0.2, 0.0)).norm() < 1e-14);
  // z0 ≠ 0: point on that plane
  w.p_world = Vec3(0.3, -0.2, 0.05);
  w.force_world = Vec3(10.0, 20.0, 400.0);
  BOOST_TEST(zmpFromWrenches(&w, 1, 0.05, zmp));
  BOOST_TEST((zmp - w.p_world).norm() < 1e-14);
}

BOOST_AUTO_TEST_CASE(zmp_two_feet_and_horizontal_moment_vanishes) {
  ContactWrench w[2];
  w[0].p_world = Vec3(0.1, 0.1, 0.0);
  w[1].p_world = Vec3(0.1, -0.1, 0.0);
  w[0].force_world = w[1].force_world = Vec3(0, 0, 220.5);
  Vec3 zmp;
  BOOST_TEST(zmpFromWrenches(w, 2, 0.0, zmp));
  BOOST_TEST((zmp - Vec3(0.1, 0.0, 0.0)).norm() < 1e-14);
  // asymmetric, with foot torques: check the defining property τ_zmp,xy = 0
  w[0].force_world = Vec3(3.0, -1.0, 300.0);
  w[1].force_world = Vec3(-2.0, 4.0, 141.0);
  w[0].torque_world = Vec3(1.5, -2.0, 0.3);
  w[1].torque_world = Vec3(-0.5, 3.0, -0.1);
  BOOST_TEST(zmpFromWrenches(w, 2, 0.0, zmp));
  Vec3 tau = Vec3::Zero();
  for (const auto& wk : w) tau += (wk.p_world - zmp).cross(wk.force_world) + wk.torque_world;
  BOOST_TEST(std::abs(tau.x()) < 1e-12);
  BOOST_TEST(std::abs(tau.y()) < 1e-12);
  BOOST_TEST(zmp.z() == 0.0);
}

BOOST_AUTO_TEST_CASE(zmp_undefined_below_minimum_normal_force) {
  ContactWrench w;
  w.p_world = Vec3(0.3, 0.1, 0.0);
  w.force_world = Vec3(0, 0, 0.5 * kZmpMinNormalForce);
  Vec3 zmp = Vec3::Constant(7.0);
  BOOST_TEST(!zmpFromWrenches(&w, 1, 0.0, zmp));
  BOOST_TEST((zmp - Vec3::Constant(7.0)).norm() == 0.0);  // untouched
  w.force_world.z() = -100.0;  // pulling on the ground
  BOOST_TEST(!zmpFromWrenches(&w, 1, 0.0, zmp));
  w.force_world.z() = std::nan("");
  BOOST_TEST(!zmpFromWrenches(&w, 1, 0.0, zmp));
  BOOST_TEST(!zmpFromWrenches(&w, 0, 0.0, zmp));
  w.force_world.z() = kZmpMinNormalForce;
  BOOST_TEST(zmpFromWrenches(&w, 1, 0.0, zmp));
}

BOOST_AUTO_TEST_CASE(cop_from_sensor_wrench) {
  // A force f applied at point c of the sole (z = 0), measured at a sensor at s:
  // torque about s is (c − s) × f. The CoP must give back c.
  const Vec3 s(0.01, -0.005, 0.045);
  const Vec3 c(0.06, 0.02, 0.0);
  const Vec3 f(8.0, -5.0, 350.0);
  Vec2 cop;
  BOOST_TEST(copFromSensorWrench(s, f, (c - s).cross(f), cop));
  BOOST_TEST((cop - c.head<2>()).norm() < 1e-14);
  // plus a pure yaw torque: no effect on the CoP
  BOOST_TEST(copFromSensorWrench(s, f, (c - s).cross(f) + Vec3(0, 0, 2.0), cop));
  BOOST_TEST((cop - c.head<2>()).norm() < 1e-14);
  // consistency with zmpFromWrenches for a foot at the world origin, sole frame = world
  ContactWrench w;
  w.p_world = s;
  w.force_world = f;
  w.torque_world = (c - s).cross(f);
  Vec3 zmp;
  BOOST_TEST(zmpFromWrenches(&w, 1, 0.0, zmp));
  BOOST_TEST((zmp.head<2>() - cop).norm() < 1e-14);
  Vec2 untouched(4, 4);
  BOOST_TEST(!copFromSensorWrench(s, Vec3(0, 0, 0.1), Vec3::Zero(), untouched));
  BOOST_TEST((untouched - Vec2(4, 4)).norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(moment_about_com) {
  const Vec3 zmp(0.05, -0.02, 0.0), com(0.0, 0.0, 0.8), f(10.0, 0.0, 441.0);
  const Vec3 tau = momentAboutCom(zmp, com, f);
  BOOST_TEST((tau - (zmp - com).cross(f)).norm() < 1e-14);
  // a force through the CoM produces no moment
  BOOST_TEST(momentAboutCom(com + 0.3 * f, com, f).norm() < 1e-12);
  // ZMP ahead of the CoM with a vertical force: pitching moment −y (backwards)
  const Vec3 t2 = momentAboutCom(Vec3(0.1, 0, 0), Vec3(0, 0, 0.8), Vec3(0, 0, 400));
  BOOST_TEST(t2.y() < 0.0);
  BOOST_TEST(std::abs(t2.x()) < 1e-14);
}
