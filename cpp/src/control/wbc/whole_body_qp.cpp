// WholeBodyQp — see the header for the formulation. This is the only
// translation unit that includes ProxQP's dense solver (slow to compile);
// Pinocchio is reached through FloatingBaseDynamics only.
#include "poise/control/wbc/whole_body_qp.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <proxsuite/proxqp/dense/dense.hpp>

namespace poise {

namespace {

constexpr double kInf = 1e20;  // ProxQP's "unbounded"

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

void requirePositive(const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string("WbcConfig.") + field + " = " + num(value) + ": expected a finite value > 0");
}
void requireNonNegative(const char* field, double value) {
  if (!(value >= 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string("WbcConfig.") + field + " = " + num(value) + ": expected a finite value >= 0");
}

/// log map of SO(3): rotation vector of R [rad]. RT-safe.
Vec3 rotationLog(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace

const char* to_string(WbcStatus s) {
  switch (s) {
    case WbcStatus::kOk: return "ok";
    case WbcStatus::kFallback: return "fallback";
    case WbcStatus::kNotInitialized: return "not_initialized";
  }
  return "unknown";
}

void WbcConfig::validate() const {
  requireNonNegative("w_com", w_com);
  requireNonNegative("kp_com", kp_com);
  requireNonNegative("kd_com", kd_com);
  requireNonNegative("w_torso", w_torso);
  requireNonNegative("kp_torso", kp_torso);
  requireNonNegative("kd_torso", kd_torso);
  requireNonNegative("w_swing", w_swing);
  requireNonNegative("kp_swing", kp_swing);
  requireNonNegative("kd_swing", kd_swing);
  requireNonNegative("w_posture", w_posture);
  requireNonNegative("kp_posture", kp_posture);
  requireNonNegative("kd_posture", kd_posture);
  requireNonNegative("w_angular_momentum", w_angular_momentum);
  requirePositive("w_accel_reg", w_accel_reg);
  requirePositive("w_force_reg", w_force_reg);
  requirePositive("friction", friction);
  requireNonNegative("torsional_friction", torsional_friction);
  requireNonNegative("min_normal_force", min_normal_force);
  requirePositive("max_normal_force", max_normal_force);
  if (max_normal_force <= min_normal_force)
    throw std::invalid_argument("WbcConfig.max_normal_force = " + num(max_normal_force) +
                                ": expected > min_normal_force = " + num(min_normal_force));
  requireNonNegative("cop_margin", cop_margin);
  requirePositive("sole.toe", sole.toe);
  requirePositive("sole.heel", sole.heel);
  requirePositive("sole.half_width", sole.half_width);
  if (cop_margin >= std::min({sole.toe, sole.heel, sole.half_width}))
    throw std::invalid_argument("WbcConfig.cop_margin = " + num(cop_margin) +
                                ": expected smaller than every sole dimension (toe, heel, half_width)");
  requirePositive("limit_horizon", limit_horizon);
  requirePositive("max_joint_acceleration", max_joint_acceleration);
  if (!(knee_lambda > 0.0 && knee_lambda <= 1.0))
    throw std::invalid_argument("WbcConfig.knee_lambda = " + num(knee_lambda) + ": expected in (0, 1]");
  for (std::size_t k = 0; k < ankles.size(); ++k) {
    if (!(ankles[k].motor_torque_max > 0.0))
      throw std::invalid_argument("WbcConfig.ankles[" + std::to_string(k) + "].motor_torque_max = " +
                                  num(ankles[k].motor_torque_max) + ": expected > 0");
  }
  for (std::size_t k = 0; k < knees.size(); ++k) {
    const auto& g = knees[k];
    if (!(g.thigh_length > 0.0) || !(g.shank_length > 0.0))
      throw std::invalid_argument("WbcConfig.knees[" + std::to_string(k) + "]: thigh_length and shank_length must be > 0");
  }
  if (max_iterations < 1)
    throw std::invalid_argument("WbcConfig.max_iterations = " + std::to_string(max_iterations) + ": expected >= 1");
  requirePositive("eps_abs", eps_abs);
  if (!(fallback_decay >= 0.0 && fallback_decay <= 1.0))
    throw std::invalid_argument("WbcConfig.fallback_decay = " + num(fallback_decay) + ": expected in [0, 1]");
  requireNonNegative("fallback_damping", fallback_damping);
}

struct WholeBodyQp::Impl {
  // Known: ProxQP's primal-dual LDLT update on an active-set change evaluates an
  // Eigen product into a heap temporary (~0.5 kB, at most one per solve here);
  // the PrimalLDLT backend allocates more (~12 per solve) and is slower here
  // (wbc.tick median 320 µs vs 142 µs). Steady-state solves allocate nothing.
  Impl(int n, int n_eq, int n_in) : qp(n, n_eq, n_in) {}
  proxsuite::proxqp::dense::QP<double> qp;
  std::array<bool, 2> last_contact{{true, true}};
  Eigen::Matrix<double, 1, Eigen::Dynamic> row_roll, row_pitch;
  VecX tmp_nv;
};

WholeBodyQp::WholeBodyQp(const RobotModel& model, const WbcConfig& config) : model_(model), config_(config) {
  config_.validate();
  if (model.contactFrames().size() != 2)
    throw std::invalid_argument("WholeBodyQp: the RobotModel must have exactly 2 contact frames (left, right sole); it has " +
                                std::to_string(model.contactFrames().size()));
  nv_ = model.nv();
  nj_ = model.numJoints();
  nx_ = nv_ + 12;
  n_in_ = 22 + 2 * nj_;
  torso_frame_id_ = model.frameId(config_.torso_frame);
  for (int k = 0; k < 2; ++k) {
    ankle_roll_[k] = model.jointIndex(config_.ankles[k].roll_joint);
    ankle_pitch_[k] = model.jointIndex(config_.ankles[k].pitch_joint);
  }
  q_lo_ = model.jointLowerLimits();
  q_hi_ = model.jointUpperLimits();
  v_max_ = model.jointVelocityLimits();
  tau_max_ = model.jointEffortLimits();
  for (const auto& g : config_.knees) {
    const int j = model.jointIndex(g.knee_joint);
    const double l1 = g.thigh_length, l2 = g.shank_length, lam = config_.knee_lambda;
    const double c = (lam * lam * (l1 + l2) * (l1 + l2) - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    const double flexion_min = std::acos(std::clamp(c, -1.0, 1.0));
    q_lo_[j] = std::max(q_lo_[j], flexion_min - g.flexion_at_zero);
    if (q_lo_[j] >= q_hi_[j])
      throw std::invalid_argument("WbcConfig.knee_lambda = " + num(lam) + ": the non-singular bound on " + g.knee_joint +
                                  " (" + num(q_lo_[j]) + " rad) is above its upper limit " + num(q_hi_[j]));
  }
  for (int j = 0; j < nj_; ++j) {
    if (!(v_max_[j] > 0.0)) v_max_[j] = kInf;  // URDF without a velocity limit
  }
  H_ = RowMatX::Zero(nx_, nx_);
  g_ = VecX::Zero(nx_);
  A_ = RowMatX::Zero(kNumEq, nx_);
  b_ = VecX::Zero(kNumEq);
  C_ = RowMatX::Zero(n_in_, nx_);
  l_ = VecX::Constant(n_in_, -kInf);
  u_ = VecX::Constant(n_in_, kInf);
  J_task_ = Mat6X::Zero(6, nv_);
  tau_prev_ = VecX::Zero(nj_);
  impl_ = std::make_unique<Impl>(nx_, kNumEq, n_in_);
  auto& s = impl_->qp.settings;
  s.eps_abs = config_.eps_abs;
  s.eps_rel = 0.0;
  s.max_iter = config_.max_iterations;
  s.verbose = false;
  s.initial_guess = proxsuite::proxqp::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT;
  impl_->row_roll.setZero(nx_);
  impl_->row_pitch.setZero(nx_);
  impl_->tmp_nv.setZero(nv_);
}

WholeBodyQp::~WholeBodyQp() = default;
WholeBodyQp::WholeBodyQp(WholeBodyQp&&) noexcept = default;

void WholeBodyQp::addTask(const Eigen::Ref<const MatX>& J, const Eigen::Ref<const VecX>& target, double weight) {
  if (weight <= 0.0) return;
  H_.topLeftCorner(nv_, nv_).noalias() += weight * J.transpose() * J;
  g_.head(nv_).noalias() -= weight * J.transpose() * target;
}

WbcStatus WholeBodyQp::solve(const FloatingBaseDynamics& dyn, const VecX& q, const VecX& v, const WbcReferences& ref,
                             const std::array<Mat2, 2>& ankle_jacobian, WbcOutput& out) {
  const WbcConfig& c = config_;
  const MatX& M = dyn.massMatrix();
  const VecX& h = dyn.nonlinearEffects();
  const int nv = nv_, nj = nj_;
  if (out.v_dot.size() != nv) out.v_dot.setZero(nv);  // first call only (sizing)
  if (out.tau.size() != nj) out.tau.setZero(nj);

  // ---------------------------------------------------------------- cost
  H_.setZero();
  g_.setZero();
  H_.diagonal().head(nv).setConstant(c.w_accel_reg);
  H_.diagonal().tail(12).setConstant(c.w_force_reg);
  const double mass = model_.mass();
  const Vec6& hdot_bias = dyn.centroidalMomentumBias();

  // CoM
  {
    const Vec3 a_des = ref.a_com + c.kd_com * (ref.v_com - dyn.comVelocity()) + c.kp_com * (ref.p_com - dyn.comPosition());
    const Vec3 target = a_des - hdot_bias.head<3>() / mass;
    addTask(dyn.comJacobian(), target, c.w_com);
  }
  // torso orientation (world-frame angular error)
  {
    dyn.frameJacobian(torso_frame_id_, J_task_);
    const Vec6 drift = dyn.frameDrift(torso_frame_id_);
    const Vec3 omega = J_task_.bottomRows<3>() * v;
    const Vec3 e = rotationLog(ref.R_torso * dyn.frameRotation(torso_frame_id_).transpose());
    const Vec3 target = ref.omega_dot_torso + c.kd_torso * (ref.omega_torso - omega) + c.kp_torso * e - drift.tail<3>();
    addTask(J_task_.bottomRows<3>(), target, c.w_torso);
  }
  // centroidal angular momentum rate: A_G,ang v̇ + (Ȧ_G v)_ang = l̇_ref
  {
    const Vec3 target = ref.l_dot_com - hdot_bias.tail<3>();
    addTask(dyn.centroidalMomentumMatrix().bottomRows<3>(), target, c.w_angular_momentum);
  }
  // swing feet
  for (int k = 0; k < 2; ++k) {
    if (ref.in_contact[k]) continue;
    const Mat6X& J = dyn.contactJacobian(k);
    const Vec6 vel = J * v;
    Vec6 err;
    err.head<3>() = ref.p_foot[k] - dyn.contactPosition(k);
    err.tail<3>() = rotationLog(ref.R_foot[k] * dyn.contactRotation(k).transpose());
    const Vec6 target = ref.a_foot[k] + c.kd_swing * (ref.v_foot[k] - vel) + c.kp_swing * err - dyn.contactDrift(k);
    addTask(J, target, c.w_swing);
  }
  // posture (joint space, diagonal)
  if (c.w_posture > 0.0) {
    for (int j = 0; j < nj; ++j) {
      const double q_ref = ref.q_posture.size() == nj ? ref.q_posture[j] : 0.0;
      const double v_ref = ref.v_posture.size() == nj ? ref.v_posture[j] : 0.0;
      const double a_des = c.kp_posture * (q_ref - q[7 + j]) + c.kd_posture * (v_ref - v[6 + j]);
      H_(6 + j, 6 + j) += c.w_posture;
      g_[6 + j] -= c.w_posture * a_des;
    }
  }

  // ---------------------------------------------------------------- equalities
  A_.setZero();
  // floating-base rows: M_u v̇ − J_c,uᵀ w = −h_u
  A_.topLeftCorner(6, nv) = M.topRows<6>();
  for (int k = 0; k < 2; ++k)
    A_.block(0, nv + 6 * k, 6, 6).noalias() = -dyn.contactJacobian(k).leftCols<6>().transpose();
  b_.head<6>() = -h.head<6>();
  for (int k = 0; k < 2; ++k) {
    const int r = 6 + 6 * k;
    if (ref.in_contact[k]) {
      A_.block(r, 0, 6, nv) = dyn.contactJacobian(k);
      b_.segment<6>(r) = -dyn.contactDrift(k);
    } else {
      A_.block(r, nv + 6 * k, 6, 6).setIdentity();
      b_.segment<6>(r).setZero();
    }
  }

  // ---------------------------------------------------------------- inequalities
  C_.setZero();
  l_.setConstant(-kInf);
  u_.setConstant(kInf);
  const double mu = c.friction, muz = c.torsional_friction, m = c.cop_margin;
  for (int k = 0; k < 2; ++k) {
    const int r = 11 * k, cf = nv + 6 * k, ct = cf + 3;
    if (!ref.in_contact[k]) continue;  // w_k = 0 by the equality; rows stay unbounded
    const Mat3& R = dyn.contactRotation(k);  // R_world_sole: sole-frame component i = R.col(i)ᵀ (world vector)
    const auto ex = R.col(0).transpose(), ey = R.col(1).transpose(), ez = R.col(2).transpose();
    C_.block<1, 3>(r + 0, cf) = ex - mu * ez;
    C_.block<1, 3>(r + 1, cf) = -ex - mu * ez;
    C_.block<1, 3>(r + 2, cf) = ey - mu * ez;
    C_.block<1, 3>(r + 3, cf) = -ey - mu * ez;
    // CoP: cop_x = −τ_y/f_z ∈ [−(heel−m), toe−m], cop_y = τ_x/f_z ∈ ±(half_width−m)
    C_.block<1, 3>(r + 4, ct) = -ey;
    C_.block<1, 3>(r + 4, cf) = -(c.sole.toe - m) * ez;
    C_.block<1, 3>(r + 5, ct) = ey;
    C_.block<1, 3>(r + 5, cf) = -(c.sole.heel - m) * ez;
    C_.block<1, 3>(r + 6, ct) = ex;
    C_.block<1, 3>(r + 6, cf) = -(c.sole.half_width - m) * ez;
    C_.block<1, 3>(r + 7, ct) = -ex;
    C_.block<1, 3>(r + 7, cf) = -(c.sole.half_width - m) * ez;
    C_.block<1, 3>(r + 8, ct) = ez;
    C_.block<1, 3>(r + 8, cf) = -muz * ez;
    C_.block<1, 3>(r + 9, ct) = -ez;
    C_.block<1, 3>(r + 9, cf) = -muz * ez;
    for (int i = 0; i < 10; ++i) u_[r + i] = 0.0;
    C_.block<1, 3>(r + 10, cf) = ez;
    l_[r + 10] = c.min_normal_force;
    u_[r + 10] = std::max(c.min_normal_force, ref.normal_force_scale[k] * c.max_normal_force);
  }
  // torque rows: τ_j = M_(6+j) v̇ + h_(6+j) − Σ_k J_k,(6+j)ᵀ w_k
  const int rt = 22;
  for (int j = 0; j < nj; ++j) {
    C_.block(rt + j, 0, 1, nv) = M.row(6 + j);
    for (int k = 0; k < 2; ++k) C_.block<1, 6>(rt + j, nv + 6 * k) = -dyn.contactJacobian(k).col(6 + j).transpose();
    l_[rt + j] = -tau_max_[j] - h[6 + j];
    u_[rt + j] = tau_max_[j] - h[6 + j];
  }
  // parallel ankles: replace the (roll, pitch) rows by the two motor rows
  for (int k = 0; k < 2; ++k) {
    const int rr = rt + ankle_roll_[k], rp = rt + ankle_pitch_[k];
    impl_->row_roll = C_.row(rr);
    impl_->row_pitch = C_.row(rp);
    const double h_roll = h[6 + ankle_roll_[k]], h_pitch = h[6 + ankle_pitch_[k]];
    const Mat2& Ja = ankle_jacobian[k];
    const double tm = c.ankles[k].motor_torque_max;
    for (int i = 0; i < 2; ++i) {
      const int r = i == 0 ? rr : rp;
      C_.row(r) = Ja(0, i) * impl_->row_roll + Ja(1, i) * impl_->row_pitch;
      const double offset = Ja(0, i) * h_roll + Ja(1, i) * h_pitch;
      l_[r] = -tm - offset;
      u_[r] = tm - offset;
    }
  }
  // joint position / velocity limits as acceleration bounds over the horizon T
  const int ra = rt + nj;
  const double T = c.limit_horizon, amax = c.max_joint_acceleration;
  for (int j = 0; j < nj; ++j) {
    const double qj = q[7 + j], vj = v[6 + j];
    const double lo_pv = std::max(2.0 * (q_lo_[j] - qj - vj * T) / (T * T), (-v_max_[j] - vj) / T);
    const double hi_pv = std::min(2.0 * (q_hi_[j] - qj - vj * T) / (T * T), (v_max_[j] - vj) / T);
    double lo = std::max(lo_pv, -amax), hi = std::min(hi_pv, amax);
    if (lo > hi) lo = hi = std::clamp(0.5 * (lo_pv + hi_pv), -amax, amax);  // conflicting: brake as well as allowed
    C_(ra + j, 6 + j) = 1.0;
    l_[ra + j] = lo;
    u_[ra + j] = hi;
  }

  // ---------------------------------------------------------------- solve
  // Never hand non-finite data to the solver (a NaN reference, a bad state).
  if (!(H_.allFinite() && g_.allFinite() && A_.allFinite() && b_.allFinite() && C_.allFinite() &&
        l_.allFinite() && u_.allFinite())) {
    fallback(v, ankle_jacobian, out);
    return out.status;
  }
  auto& qp = impl_->qp;
  if (!initialized_) {
    qp.init(H_, g_, A_, b_, C_, l_, u_);  // allocates: first tick only
    initialized_ = true;
  } else {
    // Vectors go straight into ProxQP's model: its update() would copy them
    // through temporaries (heap). Matrices pass as row-major refs (no copy).
    qp.model.g = g_;
    qp.model.b = b_;
    qp.model.l = l_;
    qp.model.u = u_;
    const bool contacts_changed = ref.in_contact != impl_->last_contact;
    if (restart_solver_) {
      qp.results.x.setZero();
      qp.results.y.setZero();
      qp.results.z.setZero();
    }
    qp.update(H_, proxsuite::nullopt, A_, proxsuite::nullopt, C_, proxsuite::nullopt, proxsuite::nullopt,
              contacts_changed || restart_solver_);
    restart_solver_ = false;
  }
  impl_->last_contact = ref.in_contact;
  qp.solve();
  const auto& res = qp.results;
  out.iterations = static_cast<int>(res.info.iter);
  const bool solved = res.info.status == proxsuite::proxqp::QPSolverOutput::PROXQP_SOLVED && res.x.allFinite();
  if (!solved) {
    restart_solver_ = true;
    fallback(v, ankle_jacobian, out);
    return out.status;
  }

  out.v_dot = res.x.head(nv);
  for (int k = 0; k < 2; ++k) out.wrench[k] = res.x.segment<6>(nv + 6 * k);
  VecX& gen = impl_->tmp_nv;  // generalized force M v̇ + h − Σ J_kᵀ w_k
  gen.noalias() = M * out.v_dot;
  gen += h;
  for (int k = 0; k < 2; ++k) gen.noalias() -= dyn.contactJacobian(k).transpose() * out.wrench[k];
  out.tau = gen.tail(nj);
  // The solver meets the limits to eps_abs; clip so that no command ever exceeds them.
  for (int j = 0; j < nj; ++j) out.tau[j] = std::clamp(out.tau[j], -tau_max_[j], tau_max_[j]);
  for (int k = 0; k < 2; ++k) {
    const Mat2& Ja = ankle_jacobian[k];
    const double tm = c.ankles[k].motor_torque_max;
    Vec2 tau_q(gen[6 + ankle_roll_[k]], gen[6 + ankle_pitch_[k]]);
    Vec2 tau_motor = Ja.transpose() * tau_q;
    if (tau_motor.cwiseAbs().maxCoeff() > tm) {
      tau_motor = tau_motor.cwiseMax(-tm).cwiseMin(tm);
      tau_q = Ja.transpose().inverse() * tau_motor;
    }
    out.tau[ankle_roll_[k]] = tau_q[0];
    out.tau[ankle_pitch_[k]] = tau_q[1];
    out.ankle_motor_torque[k] = tau_motor;
  }
  tau_prev_ = out.tau;
  out.failures = failures_;
  out.status = WbcStatus::kOk;
  return out.status;
}

void WholeBodyQp::fallback(const VecX& v, const std::array<Mat2, 2>& ankle_jacobian, WbcOutput& out) {
  // Previous torques decayed toward zero plus joint damping, within the limits:
  // a defined, smooth command while the QP recovers (never NaN).
  const WbcConfig& c = config_;
  for (int j = 0; j < nj_; ++j) {
    double t = c.fallback_decay * tau_prev_[j] - c.fallback_damping * v[6 + j];
    if (!std::isfinite(t)) t = 0.0;
    out.tau[j] = std::clamp(t, -tau_max_[j], tau_max_[j]);
  }
  for (int k = 0; k < 2; ++k) {
    const Mat2& Ja = ankle_jacobian[k];
    const double tm = c.ankles[k].motor_torque_max;
    Vec2 tau_q(out.tau[ankle_roll_[k]], out.tau[ankle_pitch_[k]]);
    Vec2 tau_motor = Ja.transpose() * tau_q;
    if (!tau_motor.allFinite()) tau_motor.setZero();
    tau_motor = tau_motor.cwiseMax(-tm).cwiseMin(tm);
    const Vec2 back = Ja.transpose().inverse() * tau_motor;
    tau_q = back.allFinite() ? back : Vec2::Zero();
    out.tau[ankle_roll_[k]] = tau_q[0];
    out.tau[ankle_pitch_[k]] = tau_q[1];
    out.ankle_motor_torque[k] = tau_motor;
  }
  out.v_dot.setZero();
  for (auto& w : out.wrench) w.setZero();
  tau_prev_ = out.tau;
  out.failures = ++failures_;
  out.status = WbcStatus::kFallback;
}

}  // namespace poise
