#include "poise/control/kinematic/embedded_motion_jacobian.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace poise {

namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;

/// The joint columns `cols` of a frame Jacobian (rows × nv) into `out` (rows × cols.size()).
template <class In, class Out>
void gatherColumns(const In& J, const std::vector<int>& cols, Out& out) {
  for (std::size_t c = 0; c < cols.size(); ++c) out.col(static_cast<Eigen::Index>(c)) = J.col(6 + cols[c]);
}

/// λ² for M = J Jᵀ (6 × 6): zero while J's smallest singular value σ is at least ε, then
/// λ_max² (1 − (σ/ε)²) (the singularity-robust inverse: exact away from a singularity, bounded at it).
double singularityDamping(const Mat6& M, double lambda_max_sq, double epsilon) {
  const double sigma_sq = std::max(Eigen::SelfAdjointEigenSolver<Mat6>(M, Eigen::EigenvaluesOnly).eigenvalues()[0], 0.0);
  const double eps_sq = epsilon * epsilon;
  return sigma_sq >= eps_sq ? 0.0 : lambda_max_sq * (1.0 - sigma_sq / eps_sq);
}

/// J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹ (6 rows: J Jᵀ is 6 × 6, fixed size).
void dampedPseudoInverse(const Mat6X& J, double lambda_max_sq, double epsilon, MatX& J_pinv) {
  Mat6 M;
  M.noalias() = J * J.transpose();
  M.diagonal().array() += singularityDamping(M, lambda_max_sq, epsilon);
  const Mat6 M_inv = Eigen::LDLT<Mat6>(M).solve(Mat6::Identity());
  J_pinv.noalias() = J.transpose() * M_inv;
}

}  // namespace

EmbeddedMotionJacobian::EmbeddedMotionJacobian(const RobotModel& model, std::size_t torso_frame_id, double damping,
                                               double singular_value)
    : model_(model), torso_frame_id_(torso_frame_id), lambda_sq_(damping * damping), epsilon_(singular_value) {
  if (!(damping > 0.0) || !std::isfinite(damping))
    throw std::invalid_argument("EmbeddedMotionJacobian: damping must be a finite value > 0, got " +
                                std::to_string(damping));
  if (!(singular_value > 0.0) || !std::isfinite(singular_value))
    throw std::invalid_argument("EmbeddedMotionJacobian: singular_value must be a finite value > 0, got " +
                                std::to_string(singular_value));
  if (model.contactFrameIds().size() != 2)
    throw std::invalid_argument("EmbeddedMotionJacobian: the robot needs two sole (contact) frames");
  // The limbs from the Jacobians at a generic configuration: a joint moves a sole iff it is on
  // that sole's chain (its column is the joint's axis, never zero).
  const int nj = model.numJoints();
  FloatingBaseDynamics dyn(model);
  VecX q = model.neutralConfiguration();
  for (int j = 0; j < nj; ++j) q[7 + j] = 0.1 + 0.01 * j;
  dyn.update(q, VecX::Zero(model.nv()));
  std::vector<int> owner(static_cast<std::size_t>(nj), -1);
  for (int k = 0; k < 2; ++k) {
    const Mat6X& J = dyn.contactJacobian(k);
    for (int j = 0; j < nj; ++j) {
      if (J.col(6 + j).norm() < 1e-12) continue;
      if (owner[static_cast<std::size_t>(j)] >= 0)
        throw std::invalid_argument("EmbeddedMotionJacobian: joint " + model.jointNames()[static_cast<std::size_t>(j)] +
                                    " moves both soles (the legs must be separate chains from the base)");
      owner[static_cast<std::size_t>(j)] = k;
      leg_[static_cast<std::size_t>(k)].push_back(j);
    }
    if (leg_[static_cast<std::size_t>(k)].empty())
      throw std::invalid_argument("EmbeddedMotionJacobian: sole frame " + model.contactFrames()[static_cast<std::size_t>(k)] +
                                  " has no joint between it and the base");
  }
  J_torso_.setZero(6, model.nv());
  dyn.frameJacobian(torso_frame_id, J_torso_);
  for (int j = 0; j < nj; ++j) {
    if (owner[static_cast<std::size_t>(j)] >= 0) {
      if (J_torso_.col(6 + j).norm() > 1e-12)
        throw std::invalid_argument("EmbeddedMotionJacobian: the torso frame " + model.frameName(torso_frame_id) +
                                    " moves with leg joint " + model.jointNames()[static_cast<std::size_t>(j)]);
      continue;
    }
    posture_.push_back(j);
  }
  const auto np = static_cast<Eigen::Index>(posture_.size());
  C_posture_.setZero(3, np);
  T_posture_.setZero(3, np);
  q_dot_posture_.setZero(np);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto n = static_cast<Eigen::Index>(leg_[k].size());
    J_leg_[k].setZero(6, n);
    G_[k].setZero(6, n);
    C_leg_[k].setZero(3, n);
    J_emc_side_[k].setZero(3, n);
    A_[k].setZero(6, n);
    J_pinv_[k].setZero(n, 6);
    P_[k].setZero(n, static_cast<Eigen::Index>(leg_[1 - k].size()));
    q_dot_leg_[k].setZero(n);
    bias_leg_[k].setZero(n);
    r_leg_[k].setZero(n);
  }
}

bool EmbeddedMotionJacobian::solve(const FloatingBaseDynamics& dyn, const EmbeddedMotionTask& task, VecX& v) {
  const int nj = model_.numJoints();
  if (v.size() != model_.nv() || task.joint_velocity.size() != nj || (task.base_leg != 0 && task.base_leg != 1))
    return false;
  if (!task.sole_twist[0].allFinite() || !task.sole_twist[1].allFinite() || !task.com_velocity.allFinite() ||
      !task.torso_angular_velocity.allFinite() || !task.joint_velocity.allFinite())
    return false;
  const auto b = static_cast<std::size_t>(task.base_leg);  // base limb 1
  const std::size_t o = 1 - b;                             // the other leg, limb 2
  for (std::size_t k = 0; k < 2; ++k) {
    gatherColumns(dyn.contactJacobian(static_cast<int>(k)), leg_[k], J_leg_[k]);
    gatherColumns(dyn.comJacobian(), leg_[k], C_leg_[k]);
    for (std::size_t c = 0; c < leg_[k].size(); ++c)
      bias_leg_[k][static_cast<Eigen::Index>(c)] = task.joint_velocity[leg_[k][c]];
  }
  dyn.frameJacobian(torso_frame_id_, J_torso_);
  for (std::size_t c = 0; c < posture_.size(); ++c) {
    const Eigen::Index col = 6 + posture_[c];
    C_posture_.col(static_cast<Eigen::Index>(c)) = dyn.comJacobian().col(col);
    T_posture_.col(static_cast<Eigen::Index>(c)) = J_torso_.col(col).tail<3>();
    q_dot_posture_[static_cast<Eigen::Index>(c)] = task.joint_velocity[posture_[c]];
  }
  const Mat6 B1 = dyn.contactJacobian(static_cast<int>(b)).leftCols<6>();
  const Mat6 B2 = dyn.contactJacobian(static_cast<int>(o)).leftCols<6>();
  const Eigen::Matrix<double, 3, 6> C_b = dyn.comJacobian().leftCols<6>();
  const Eigen::Matrix<double, 3, 6> T_b = J_torso_.bottomRows<3>().leftCols<6>();
  // eq. 8: v_b = g₀ − G q̇₁ (B₁ is the rigid transform of the base twist to the sole: invertible)
  const Mat6 B1_inv = Eigen::PartialPivLU<Mat6>(B1).inverse();
  Mat6X& G = G_[b];
  G.noalias() = B1_inv * J_leg_[b];
  const Vec6 g0 = B1_inv * task.sole_twist[b];
  // eq. 5 for the other leg: q̇₂ = r₂ + P₂ q̇₁, r₂ = q̇₂⁰ + J₂⁺ (ẋ₂ − B₂ g₀ − J₂ q̇₂⁰), P₂ = J₂⁺ B₂ G
  dampedPseudoInverse(J_leg_[o], lambda_sq_, epsilon_, J_pinv_[o]);
  Mat6X& A = A_[b];
  A.noalias() = B2 * G;  // B₂ G first (X₂₁ J₁ of eq. 9); A is assembled below
  P_[o].noalias() = J_pinv_[o] * A;
  Vec6 e2 = task.sole_twist[o] - B2 * g0;
  e2.noalias() -= J_leg_[o] * bias_leg_[o];
  r_leg_[o] = bias_leg_[o];
  r_leg_[o].noalias() += J_pinv_[o] * e2;
  // eqs. 12–13
  Mat3X& J_emc = J_emc_side_[b];
  J_emc = C_leg_[b];
  J_emc.noalias() -= C_b * G;
  J_emc.noalias() += C_leg_[o] * P_[o];
  c_dot_emc_ = task.com_velocity - C_b * g0;
  c_dot_emc_.noalias() -= C_leg_[o] * r_leg_[o];
  c_dot_emc_.noalias() -= C_posture_ * q_dot_posture_;
  // the torso's rate: ω_t = T_b (g₀ − G q̇₁) + T_p q̇_p
  Vec6 rhs;
  rhs.head<3>() = c_dot_emc_;
  rhs.tail<3>() = task.torso_angular_velocity - T_b * g0;
  rhs.tail<3>().noalias() -= T_posture_ * q_dot_posture_;
  A.topRows<3>() = J_emc;
  A.bottomRows<3>().noalias() = -T_b * G;
  // q̇₁ = q̇₁⁰ + Aᵀ (A Aᵀ + λ² I)⁻¹ (rhs − A q̇₁⁰)
  Mat6 M;
  M.noalias() = A * A.transpose();
  M.diagonal().array() += singularityDamping(M, lambda_sq_, epsilon_);
  rhs.noalias() -= A * bias_leg_[b];
  const Vec6 y = Eigen::LDLT<Mat6>(M).solve(rhs);
  VecX& q1 = q_dot_leg_[b];
  q1 = bias_leg_[b];
  q1.noalias() += A.transpose() * y;
  VecX& q2 = q_dot_leg_[o];
  q2 = r_leg_[o];
  q2.noalias() += P_[o] * q1;
  const Vec6 v_b = g0 - G * q1;
  if (!v_b.allFinite() || !q1.allFinite() || !q2.allFinite()) return false;
  v.head<6>() = v_b;
  for (std::size_t k = 0; k < 2; ++k)
    for (std::size_t c = 0; c < leg_[k].size(); ++c) v[6 + leg_[k][c]] = q_dot_leg_[k][static_cast<Eigen::Index>(c)];
  for (std::size_t c = 0; c < posture_.size(); ++c) v[6 + posture_[c]] = q_dot_posture_[static_cast<Eigen::Index>(c)];
  last_base_ = task.base_leg;
  return true;
}

}  // namespace poise
