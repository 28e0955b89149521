// FloatingBaseDynamics — per-tick rigid-body quantities over the precompiled
// libpinocchio_default algorithms. Every Pinocchio call passes
// Eigen::Ref<const VectorXd> arguments so that it resolves to the explicit
// instantiations in the shared library (nothing heavy is instantiated here).
//
// RT-safety: Data and every output are sized in the constructor; update() only
// writes into them (assignments between equal-sized matrices and .noalias()
// products never allocate). tests/cpp/dynamics checks this with a malloc counter.
#include "poise/dynamics/floating_base_dynamics.hpp"

#include <cassert>

#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

namespace poise {

namespace {
using CRef = Eigen::Ref<const Eigen::VectorXd>;
}  // namespace

FloatingBaseDynamics::FloatingBaseDynamics(const RobotModel& model)
    : model_(model), data_(std::make_unique<pinocchio::Data>(model.pin())) {
  const int nv = model.nv();
  const std::size_t nc = model.contactFrames().size();
  M_ = MatX::Zero(nv, nv);
  nle_ = VecX::Zero(nv);
  g_ = VecX::Zero(nv);
  zero_v_ = VecX::Zero(nv);
  p_com_world_.setZero();
  v_com_world_.setZero();
  J_com_world_ = Mat3X::Zero(3, nv);
  A_g_ = Mat6X::Zero(6, nv);
  h_g_.setZero();
  hdot_bias_.setZero();
  J_contact_.assign(nc, Mat6X::Zero(6, nv));
  drift_contact_.assign(nc, Vec6::Zero());
  p_contact_world_.assign(nc, Vec3::Zero());
  R_world_contact_.assign(nc, Mat3::Identity());
  // Outputs are well defined (neutral configuration, zero velocity) from the start.
  const VecX q0 = model.neutralConfiguration();
  update(q0, zero_v_);
}

FloatingBaseDynamics::FloatingBaseDynamics(FloatingBaseDynamics&&) noexcept = default;
FloatingBaseDynamics::~FloatingBaseDynamics() = default;

void FloatingBaseDynamics::updateCentroidal(const VecX& q, const VecX& v) {
  const pinocchio::Model& model = model_.pin();
  pinocchio::Data& data = *data_;
  assert(q.size() == model.nq && v.size() == model.nv);

  // A_G about the CoM, world axes (also data.com[0]).
  pinocchio::computeCentroidalMap(model, data, CRef(q));
  A_g_ = data.Ag;
  // Kinematics at (q, v, v̇ = 0), then the momentum pass: with v̇ = 0,
  // ḣ_G = A_G v̇ + Ȧ_G v = Ȧ_G v (data.dhg); data.hg = h_G, data.vcom[0] = ṗ_com.
  pinocchio::forwardKinematics(model, data, CRef(q), CRef(v), CRef(zero_v_));
  pinocchio::computeCentroidalMomentumTimeVariation(model, data);
  h_g_ = data.hg.toVector();
  hdot_bias_ = data.dhg.toVector();
  p_com_world_ = data.com[0];
  v_com_world_ = data.vcom[0];
  // Linear momentum = m ṗ_com  ⇒  J_com = (linear rows of A_G) / m.
  J_com_world_ = A_g_.topRows<3>() / model_.mass();
}

void FloatingBaseDynamics::update(const VecX& q, const VecX& v) {
  const pinocchio::Model& model = model_.pin();
  pinocchio::Data& data = *data_;
  assert(q.size() == model.nq && v.size() == model.nv);

  // Two algorithms, four passes, for everything (instead of crba, rnea, the centroidal
  // map, a kinematics pass, the momentum rate and the joint Jacobians: six).
  // crba in the WORLD convention fills the upper triangle of M (armature
  // included) and, on the way, the placements data.oMi, the world joint
  // Jacobians data.J, the CoM and A_G about it (data.Ag, world axes).
  pinocchio::crba(model, data, CRef(q), pinocchio::Convention::WORLD);
  data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
  M_ = data.M;
  // The RNEA at (q, v, v̇ = 0) with a_0 = −g: nle = C v + g, the joint
  // velocities data.v, the accelerations a_gf (gravity included) and the
  // spatial forces data.f (a child's accumulated into its parent).
  nle_ = pinocchio::nonLinearEffects(model, data, CRef(q), CRef(v));

  // --- centre of mass / centroidal momentum -----------------------------------
  A_g_ = data.Ag;
  h_g_.noalias() = A_g_ * v;
  p_com_world_ = data.com[0];
  v_com_world_ = h_g_.head<3>() / model_.mass();
  // ḣ_G at v̇ = 0 from the RNEA's root forces: Σ_(root joints) ⁰X_i* f_i is
  // the world wrench about the origin that produces Ȧ v while holding the
  // weight, [Ȧ_G v]_lin − m g; about the CoM the weight has no moment.
  Vec6 w = Vec6::Zero();
  for (pinocchio::JointIndex i = 1; i < static_cast<pinocchio::JointIndex>(model.njoints); ++i)
    if (model.parents[i] == 0) w += data.oMi[i].act(data.f[i]).toVector();
  hdot_bias_.head<3>() = w.head<3>() + model_.mass() * model.gravity.linear();
  hdot_bias_.tail<3>() = w.tail<3>() - p_com_world_.cross(w.head<3>());
  // The classical accelerations at v̇ = 0 for the frame drifts (data.a): the
  // RNEA's a_gf carry the world's −g, in each joint's frame R_iᵀ(−g).
  for (pinocchio::JointIndex i = 1; i < static_cast<pinocchio::JointIndex>(model.njoints); ++i) {
    data.a[i].linear() = data.a_gf[i].linear() + data.oMi[i].rotation().transpose() * model.gravity.linear();
    data.a[i].angular() = data.a_gf[i].angular();
  }
  // Linear momentum = m ṗ_com  ⇒  J_com = (linear rows of A_G) / m.
  J_com_world_ = A_g_.topRows<3>() / model_.mass();

  // Generalized gravity without another RNEA pass: the potential is
  // V = −m g·p_com, so g(q) = ∂V/∂q = −m J_comᵀ g = −(linear rows of A_G)ᵀ g
  // (exact; checked against rnea(q, 0, 0) in the tests).
  g_.noalias() = A_g_.topRows<3>().transpose() * (-model.gravity.linear());

  // --- frames: placements, Jacobians, drift ------------------------------------
  // data.oMi / data.J from crba, data.v and data.a from the RNEA: data.a holds
  // the bias accelerations, so the classical frame acceleration is J̇ v.
  // Only the frames used here are placed (not all of the model's, ~55 SE3
  // products); framePosition()/frameRotation() place theirs on demand.
  const auto& ids = model_.contactFrameIds();
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto fid = static_cast<pinocchio::FrameIndex>(ids[k]);
    J_contact_[k].setZero();  // getFrameJacobian writes only the supporting columns
    pinocchio::getFrameJacobian(model, data, fid, pinocchio::LOCAL_WORLD_ALIGNED, J_contact_[k]);
    drift_contact_[k] =
        pinocchio::getFrameClassicalAcceleration(model, data, fid, pinocchio::LOCAL_WORLD_ALIGNED).toVector();
    const pinocchio::SE3& oMf = pinocchio::updateFramePlacement(model, data, fid);
    p_contact_world_[k] = oMf.translation();
    R_world_contact_[k] = oMf.rotation();
  }
}

void FloatingBaseDynamics::updateKinematics(const VecX& q) {
  assert(q.size() == model_.pin().nq);
  pinocchio::forwardKinematics(model_.pin(), *data_, CRef(q));
}

const Vec3& FloatingBaseDynamics::framePosition(std::size_t frame_id) const {
  assert(frame_id < data_->oMf.size());
  // Placed on demand from the joint placements of the last update: a cache
  // entry of Data, hence through the (non-const) pointee of data_.
  return pinocchio::updateFramePlacement(model_.pin(), *data_, static_cast<pinocchio::FrameIndex>(frame_id))
      .translation();
}

const Mat3& FloatingBaseDynamics::frameRotation(std::size_t frame_id) const {
  assert(frame_id < data_->oMf.size());
  return pinocchio::updateFramePlacement(model_.pin(), *data_, static_cast<pinocchio::FrameIndex>(frame_id))
      .rotation();
}

void FloatingBaseDynamics::frameJacobian(std::size_t frame_id, Mat6X& J) const {
  assert(frame_id < data_->oMf.size() && J.cols() == model_.nv());
  J.setZero();  // getFrameJacobian writes only the supporting columns
  // getFrameJacobian only reads data.J / data.oMi (filled by update()); it takes
  // a non-const Data for its frame-placement cache, which it sets itself.
  pinocchio::getFrameJacobian(model_.pin(), *data_, static_cast<pinocchio::FrameIndex>(frame_id),
                              pinocchio::LOCAL_WORLD_ALIGNED, J);
}

Vec3 FloatingBaseDynamics::frameAngularVelocity(std::size_t frame_id) const {
  assert(frame_id < data_->oMf.size());
  return pinocchio::getFrameVelocity(model_.pin(), *data_, static_cast<pinocchio::FrameIndex>(frame_id),
                                     pinocchio::LOCAL_WORLD_ALIGNED)
      .angular();
}

Vec6 FloatingBaseDynamics::frameDrift(std::size_t frame_id) const {
  assert(frame_id < data_->oMf.size());
  return pinocchio::getFrameClassicalAcceleration(model_.pin(), *data_, static_cast<pinocchio::FrameIndex>(frame_id),
                                                  pinocchio::LOCAL_WORLD_ALIGNED)
      .toVector();
}

}  // namespace poise
