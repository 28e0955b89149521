// WholeBodyQp — see the header for the formulation. This is the only
// translation unit that includes ProxQP's dense solver (slow to compile);
// Pinocchio is reached through FloatingBaseDynamics only.
#include "poise/control/wbc/whole_body_qp.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include "poise/common/proxqp_dense.hpp"  // before any other proxsuite header

#include "poise/common/config_error.hpp"

namespace poise {

namespace {

constexpr double kInf = 1e20;  // ProxQP's "unbounded"

// True if every entry is finite. Eigen's allFinite() compares entry by entry
// without vectorizing (~19k instructions a tick over H, C, l, u); a sum is
// non-finite as soon as one entry is. (It also overflows past ~1e308, which
// only sends a QP of absurd magnitude to the safe fallback.)
template <typename Derived>
bool allFiniteBySum(const Eigen::DenseBase<Derived>& x) {
  return std::isfinite(x.sum());
}
using Mat6 = Eigen::Matrix<double, 6, 6>;

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

/// log map of SO(3): rotation vector of R [rad]. RT-safe.
Vec3 rotationLog(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

/// The frame the contact wrench constraints of a foot in contact are posed in:
/// the ground's (level ground: world z normal) with the sole's heading, or,
/// level_ground_contacts = false, the sole's own frame. RT-safe.
Mat3 contactConstraintFrame(const WbcConfig& c, const Mat3& R_sole) {
  if (!c.level_ground_contacts) return R_sole;
  const double yaw = std::atan2(R_sole(1, 0), R_sole(0, 0));
  return Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
}

/// A foot pivoting on a sole edge: the edge point from the sole origin d and
/// the edge's axis a (world), and its contact equality J v̇ + J̇ v = E α + e
/// (E = [d × a; a], e = [−ω × (ω × d); 0]: the edge point does not accelerate). RT-safe.
struct TiltPivot {
  Vec3 d, a;
  Vec6 E, e;
};
TiltPivot tiltPivot(const WbcConfig& c, const FloatingBaseDynamics& dyn, int k, SoleEdge edge, const VecX& v) {
  const Mat3& R = dyn.contactRotation(k);
  TiltPivot p;
  p.a = R.col(1);
  p.d = R.col(0) * (edge == SoleEdge::kToe ? c.sole.toe : -c.sole.heel);
  const Vec3 w = dyn.contactJacobian(k).bottomRows<3>() * v;
  p.E << p.d.cross(p.a), p.a;
  p.e << -w.cross(w.cross(p.d)), Vec3::Zero();
  return p;
}

/// The contact rows of foot k on w_k = [f; τ] (11 × 6) and their bounds: the
/// friction pyramid, the CoP box (a tilting foot: the moment about its edge
/// = 0 instead of the fore-aft CoP rows), yaw friction and the normal force.
/// Rows with lo = −∞ / hi = +∞ are left as given. RT-safe.
void contactRows(const WbcConfig& c, const Mat3& R, const TiltPivot* pivot, double f_max,
                 Eigen::Matrix<double, 11, 6>& Ck, Eigen::Matrix<double, 11, 1>& lo, Eigen::Matrix<double, 11, 1>& hi) {
  const double mu = c.friction, muz = c.torsional_friction, m = c.cop_margin;
  const auto ex = R.col(0).transpose(), ey = R.col(1).transpose(), ez = R.col(2).transpose();
  Ck.setZero();
  Ck.block<1, 3>(0, 0) = ex - mu * ez;
  Ck.block<1, 3>(1, 0) = -ex - mu * ez;
  Ck.block<1, 3>(2, 0) = ey - mu * ez;
  Ck.block<1, 3>(3, 0) = -ey - mu * ez;
  // CoP: cop_x = −τ_y/f_z ∈ [−(heel−m), toe−m], cop_y = τ_x/f_z ∈ ±(half_width−m)
  Ck.block<1, 3>(4, 3) = -ey;
  Ck.block<1, 3>(4, 0) = -(c.sole.toe - m) * ez;
  Ck.block<1, 3>(5, 3) = ey;
  Ck.block<1, 3>(5, 0) = -(c.sole.heel - m) * ez;
  Ck.block<1, 3>(6, 3) = ex;
  Ck.block<1, 3>(6, 0) = -(c.sole.half_width - m) * ez;
  Ck.block<1, 3>(7, 3) = -ex;
  Ck.block<1, 3>(7, 0) = -(c.sole.half_width - m) * ez;
  Ck.block<1, 3>(8, 3) = ez;
  Ck.block<1, 3>(8, 0) = -muz * ez;
  Ck.block<1, 3>(9, 3) = -ez;
  Ck.block<1, 3>(9, 0) = -muz * ez;
  Ck.block<1, 3>(10, 0) = ez;
  lo.setConstant(-kInf);
  hi.setZero();
  hi.head<4>().setConstant(-mu * c.friction_force_margin);  // |f_t| ≤ μ (f_z − margin)
  lo[10] = c.min_normal_force;
  hi[10] = std::max(c.min_normal_force, f_max);
  if (pivot) {
    // Line contact: the moments about the edge point, τ_e = τ − d × f (u·τ_e = uᵀτ − (u × d)ᵀ f),
    // on the contact frame's axes (level ground: a foot's roll or yaw would otherwise let roll and
    // yaw moments enter its pitch row, which the QP exploits with internal forces). The pitch
    // moment about the edge is 0 (the CoP on the edge); CoP across the sole and yaw as flat.
    const auto about_edge = [&](int row, const Vec3& u) { Ck.block<1, 3>(row, 0) -= u.cross(pivot->d).transpose(); };
    Ck.row(4).setZero();
    Ck.block<1, 3>(4, 3) = ey;
    about_edge(4, R.col(1));
    lo[4] = 0.0;
    Ck.row(5).setZero();
    hi[5] = kInf;
    about_edge(6, R.col(0));
    about_edge(7, -R.col(0));
    about_edge(8, R.col(2));
    about_edge(9, -R.col(2));
  }
}

/// A WbcReferences weight factor: ≥ 0 and finite, else 1 (the configured weight). RT-safe.
double weightScale(double s) { return std::isfinite(s) && s >= 0.0 ? s : 1.0; }

/// The PD tasks of the cost in one place, for the reduced solve and the
/// full-space reference: calls task(J, target, weight) for the CoM, the torso
/// orientation, the angular-momentum rate and each swing foot. RT-safe.
template <class Task>
void forEachTask(const WbcConfig& c, const FloatingBaseDynamics& dyn, double mass, std::size_t torso_frame,
                 const VecX& v, const WbcReferences& ref, Mat6X& J_torso, Task&& task) {
  const Vec6& hdot_bias = dyn.centroidalMomentumBias();
  const Vec3 com_target =
      comAccelerationDemand(c, ref, dyn.comPosition(), dyn.comVelocity()) - hdot_bias.head<3>() / mass;
  const double w_com = c.w_com * weightScale(ref.com_weight_scale);
  if (c.com_height_weight_ratio == 1.0) {
    task(dyn.comJacobian(), com_target, w_com);
  } else {  // horizontal and vertical rows weighted apart
    task(dyn.comJacobian().topRows<2>(), Vec2(com_target.head<2>()), w_com);
    task(dyn.comJacobian().bottomRows<1>(), Eigen::Matrix<double, 1, 1>(com_target.z()),
         c.com_height_weight_ratio * w_com);
  }
  // torso orientation (world-frame angular error)
  dyn.frameJacobian(torso_frame, J_torso);
  const Vec6 drift = dyn.frameDrift(torso_frame);
  const Vec3 omega = J_torso.bottomRows<3>() * v;
  const Vec3 e = rotationLog(ref.R_torso * dyn.frameRotation(torso_frame).transpose());
  task(J_torso.bottomRows<3>(),
       Vec3(ref.omega_dot_torso + c.kd_torso * (ref.omega_torso - omega) + c.kp_torso * e - drift.tail<3>()),
       c.w_torso * weightScale(ref.torso_weight_scale));
  // centroidal angular momentum rate: A_G,ang v̇ + (Ȧ_G v)_ang = l̇_ref
  const auto A_ang = dyn.centroidalMomentumMatrix().bottomRows<3>();
  const Vec3 l_dot_target = ref.l_dot_com - hdot_bias.tail<3>();
  const double w_l = c.w_angular_momentum * weightScale(ref.angular_momentum_weight_scale);
  const double n_held = ref.angular_momentum_held_axis.norm();
  if (!(n_held >= 0.99 && n_held <= 1.01)) {
    task(A_ang, l_dot_target, w_l);
  } else {
    // rows in the basis (u, e1, e2) of the held axis u; the torso's Jacobian
    // rows (added above) are free scratch now
    const Vec3 u = ref.angular_momentum_held_axis / n_held;
    const Vec3 e1 = (std::abs(u.z()) < 0.9 ? u.cross(Vec3::UnitZ()) : u.cross(Vec3::UnitX())).normalized();
    Mat3 B;
    B.row(0) = u.transpose();
    B.row(1) = e1.transpose();
    B.row(2) = u.cross(e1).transpose();
    J_torso.topRows<3>() = B.lazyProduct(A_ang);
    const double k_d = std::isfinite(ref.angular_momentum_held_damping) && ref.angular_momentum_held_damping > 0.0
                           ? ref.angular_momentum_held_damping
                           : 0.0;
    const double L_u = u.dot(A_ang * v);
    task(J_torso.topRows<1>(), Eigen::Matrix<double, 1, 1>(u.dot(l_dot_target) - k_d * L_u),
         c.w_angular_momentum * weightScale(ref.angular_momentum_held_weight_scale));
    task(J_torso.middleRows<2>(1), Vec2(e1.dot(l_dot_target), B.row(2).dot(l_dot_target)), w_l);
  }
  // swing feet
  for (int k = 0; k < 2; ++k) {
    if (ref.in_contact[k]) continue;
    const Mat6X& J = dyn.contactJacobian(k);
    const Vec6 vel = J * v;
    Vec6 err;
    err.head<3>() = ref.p_foot[k] - dyn.contactPosition(k);
    err.tail<3>() = rotationLog(ref.R_foot[k] * dyn.contactRotation(k).transpose());
    task(J, Vec6(ref.a_foot[k] + c.kd_swing * (ref.v_foot[k] - vel) + c.kp_swing * err - dyn.contactDrift(k)), c.w_swing);
  }
}

/// Posture task's acceleration demand of joint j [rad/s²]. RT-safe.
/// The posture task's weight on one joint this tick: the waist's own factor or the rest's.
double postureWeight(const WbcConfig& c, const WbcReferences& ref, bool waist) {
  return c.w_posture * weightScale(waist ? ref.waist_posture_weight_scale : ref.posture_weight_scale);
}

double postureAcceleration(const WbcConfig& c, const WbcReferences& ref, const VecX& q, const VecX& v, int j, int nj) {
  const double q_ref = ref.q_posture.size() == nj ? ref.q_posture[j] : 0.0;
  const double v_ref = ref.v_posture.size() == nj ? ref.v_posture[j] : 0.0;
  return c.kp_posture * (q_ref - q[7 + j]) + c.kd_posture * (v_ref - v[6 + j]);
}

}  // namespace

Vec3 comAccelerationDemand(const WbcConfig& c, const WbcReferences& ref, const Vec3& p_com, const Vec3& v_com) {
  const Vec3 e_v = ref.v_com - v_com, e_p = ref.p_com - p_com;
  if (!(ref.com_kp_scale.allFinite() && ref.com_kd_scale.allFinite()))
    return ref.a_com + c.kd_com * e_v + c.kp_com * e_p;
  return ref.a_com + c.kd_com * (ref.com_kd_scale * e_v) + c.kp_com * (ref.com_kp_scale * e_p);
}

const char* to_string(WbcStatus s) {
  switch (s) {
    case WbcStatus::kOk: return "ok";
    case WbcStatus::kFallback: return "fallback";
    case WbcStatus::kNotInitialized: return "not_initialized";
    case WbcStatus::kRelaxedLimits: return "relaxed_limits";
  }
  return "unknown";
}

void WbcConfig::validate() const {
  const std::string owner = "WbcConfig";
  checkRanges(owner, *this);
  checkRanges(owner + ".sole", sole);
  checkRanges(owner + ".jerk", jerk);
  if (solver != WbcSolver::kQp && solver != WbcSolver::kJerk)
    throwConfigError(owner, "solver", std::to_string(static_cast<int>(solver)), "qp or jerk");
  if (max_normal_force <= min_normal_force)
    throwConfigError(owner, "max_normal_force", max_normal_force, "> min_normal_force = " + num(min_normal_force));
  if (friction_force_margin > min_normal_force)
    throwConfigError(owner, "friction_force_margin", friction_force_margin,
                     "<= min_normal_force = " + num(min_normal_force) +
                         " (a foot at its minimum load would have no feasible tangential force)");
  if (cop_margin >= std::min({sole.toe, sole.heel, sole.half_width}))
    throwConfigError(owner, "cop_margin", cop_margin, "smaller than every sole dimension (toe, heel, half_width)");
  for (std::size_t k = 0; k < ankles.size(); ++k) {
    const std::string ankle = owner + ".ankles[" + std::to_string(k) + "]";
    if (ankles[k].kind != AnkleKind::kParallel && ankles[k].kind != AnkleKind::kSerial)
      throwConfigError(ankle, "kind", std::to_string(static_cast<int>(ankles[k].kind)), "parallel or serial");
    if (ankles[k].kind == AnkleKind::kParallel) checkRanges(ankle, ankles[k]);
  }
  for (std::size_t k = 0; k < knees.size(); ++k) checkRanges(owner + ".knees[" + std::to_string(k) + "]", knees[k]);
  requireConfig(accept_residual >= eps_abs, owner, "accept_residual", accept_residual,
                "a finite value >= eps_abs = " + num(eps_abs));
}

namespace {

/// One dependent 6-row block of the elimination x = T z + t:
/// x.segment<6>(row) = B.leftCols(ncols) · z.head(ncols) + b.
struct DependentBlock {
  int row{0}, ncols{0};
  Eigen::Matrix<double, 6, Eigen::Dynamic> B;
  Vec6 b{Vec6::Zero()};
};

}  // namespace

struct WholeBodyQp::Impl {
  // The primal-dual LDLT backend is forced: ProxQP's automatic choice picks
  // PrimalLDLT for this shape (nz = 21, 64 inequalities, no equalities), which
  // allocates on every refactorization and needs ~2.5× longer (qp.solve
  // median 131 µs vs 49 µs on recorded wbc.tick problems).
  // Its LDLT update on an active-set change allocated an Eigen temporary now
  // and then; poise/common/proxqp_dense.hpp removes it: no solve allocates.
  Impl(int nz, int n_in)
      : qp(nz, 0, n_in, false, proxsuite::proxqp::HessianType::Dense, proxsuite::proxqp::DenseBackend::PrimalDualLDLT) {}
  proxsuite::proxqp::dense::QP<double> qp;
  std::array<bool, 2> last_contact{{true, true}};
  std::array<SoleEdge, 2> last_tilt{{SoleEdge::kNone, SoleEdge::kNone}};
  std::array<TiltPivot, 2> pivot{};  // this tick's pivot of each tilting foot (eliminate → assembleConstraints)
  // the elimination x = T z + t of this tick: z_i = x[free_x[i]] (identity rows),
  // dependent blocks, every other row of x is 0 (the wrench of a foot in the air)
  std::vector<int> free_x, z_of_x;  // z_of_x[x index] = i or −1
  std::array<DependentBlock, 3> dep;
  int n_dep{0};
  VecX x, x_prev;                   // full-space solution (nv + 12)
  VecX diag, lin;                   // separable cost ½ Σ d_i x_i² + lin_i x_i (full space)
  MatX Jz;                          // stacked task rows in z, weighted by √β
  VecX rz;                          // their residual at z = 0
  Mat6X E;                          // floating-base rows in z (all but the solved wrench)
  Vec6 e{Vec6::Zero()};
  Mat6X tmp6;                       // 6 × nz scratch
  Eigen::Matrix<double, Eigen::Dynamic, 6> JkT;  // −J_k,jointsᵀ (nj × 6)
  VecX coff, lo, hi;                // inequality rows: lo ≤ C_z z + coff ≤ hi
  Eigen::Matrix<double, 1, Eigen::Dynamic> row_roll, row_pitch;
  VecX tmp_nv;

  /// Rz += R · T[x0 : x0 + R.cols(), :],  off += R · t[x0 : x0 + R.cols()]
  /// for a block R of rows acting on x[x0 : x0 + R.cols()] (a dependent block
  /// lies entirely inside or outside that range by construction).
  template <class DR, class DZ, class DO>
  void reduce(const Eigen::MatrixBase<DR>& R, int x0, DZ&& Rz, DO&& off) const {
    const int x1 = x0 + static_cast<int>(R.cols());
    const int nz = static_cast<int>(free_x.size());
    for (int i = 0; i < nz; ++i) {
      const int xi = free_x[i];
      if (xi >= x0 && xi < x1) Rz.col(i) += R.col(xi - x0);
    }
    for (int d = 0; d < n_dep; ++d) {
      const DependentBlock& D = dep[d];
      if (D.row < x0 || D.row + 6 > x1) continue;
      const auto Rd = R.middleCols(D.row - x0, 6);
      Rz.leftCols(D.ncols).noalias() += Rd * D.B.leftCols(D.ncols);
      off.noalias() += Rd * D.b;
    }
  }
};

WholeBodyQp::WholeBodyQp(const RobotModel& model, const WbcConfig& config) : model_(model), config_(config) {
  config_.validate();
  if (model.contactFrames().size() != 2)
    throw std::invalid_argument("WholeBodyQp: the RobotModel must have exactly 2 contact frames (left, right sole); it has " +
                                std::to_string(model.contactFrames().size()));
  nv_ = model.nv();
  nj_ = model.numJoints();
  nx_ = nv_ + 12;
  na_ = config_.foot_tilting ? 2 : 0;
  nz_ = nj_ + na_;
  n_in_ = 22 + 2 * nj_ + na_;
  torso_frame_id_ = model.frameId(config_.torso_frame);
  for (int k = 0; k < 2; ++k) {
    ankle_roll_[k] = model.jointIndex(config_.ankles[k].roll_joint);
    ankle_pitch_[k] = model.jointIndex(config_.ankles[k].pitch_joint);
  }
  // The joints that move each contact frame (structural non-zeros of its
  // Jacobian): the elimination needs 6 contiguous, disjoint leg joints per foot.
  {
    FloatingBaseDynamics dyn(model);
    VecX q0 = model.neutralConfiguration();
    dyn.update(q0, VecX::Zero(nv_));
    std::vector<bool> used(nv_, false);
    for (int k = 0; k < 2; ++k) {
      std::vector<int> cols;
      for (int i = 6; i < nv_; ++i)
        if (dyn.contactJacobian(k).col(i).squaredNorm() > 0.0) cols.push_back(i);
      const bool contiguous = cols.size() == 6 && cols.back() - cols.front() == 5;
      if (!contiguous || used[cols.front()] || used[cols.back()]) {
        std::string list;
        for (int i : cols) list += (list.empty() ? "" : ", ") + model.jointNames()[i - 6];
        throw std::invalid_argument("WholeBodyQp: contact frame '" + model.contactFrames()[k] + "' is moved by " +
                                    std::to_string(cols.size()) + " joints (" + list +
                                    "); the reduced QP needs exactly 6 consecutive leg joints per foot, not shared");
      }
      leg_start_[k] = cols.front();
      for (int i : cols) used[i] = true;
    }
    for (int i = 6; i < nv_; ++i)
      if (!used[i]) upper_.push_back(i);
    // the waist: the joints on the chain from the base to the torso frame (its Jacobian's structural non-zeros)
    Mat6X J_torso = Mat6X::Zero(6, nv_);
    dyn.frameJacobian(torso_frame_id_, J_torso);
    waist_joint_.assign(nj_, 0);
    for (int i = 6; i < nv_; ++i) waist_joint_[i - 6] = J_torso.col(i).squaredNorm() > 0.0 ? 1 : 0;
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
  H_ = RowMatX::Zero(nz_, nz_);
  g_ = VecX::Zero(nz_);
  C_ = RowMatX::Zero(n_in_, nz_);
  l_ = VecX::Constant(n_in_, -kInf);
  u_ = VecX::Constant(n_in_, kInf);
  J_task_ = Mat6X::Zero(6, nv_);
  tau_prev_ = VecX::Zero(nj_);
  impl_ = std::make_unique<Impl>(nz_, n_in_);
  auto& s = impl_->qp.settings;
  s.eps_abs = config_.eps_abs;
  s.eps_rel = 0.0;
  s.max_iter = config_.max_iterations;
  s.max_iter_in = config_.max_inner_iterations;
  s.verbose = false;
  s.initial_guess = proxsuite::proxqp::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT;
  Impl& I = *impl_;
  I.free_x.assign(nz_, 0);
  I.z_of_x.assign(nx_, -1);
  for (auto& D : I.dep) D.B = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, nz_);
  I.x = VecX::Zero(nx_);
  I.x_prev = VecX::Zero(nx_);
  I.diag = VecX::Zero(nx_);
  I.lin = VecX::Zero(nx_);
  I.Jz = MatX::Zero(9 + 12, nz_);  // CoM, torso, angular momentum (3 each), two swing feet (6 each)
  I.rz = VecX::Zero(9 + 12);
  I.E = Mat6X::Zero(6, nz_);
  I.tmp6 = Mat6X::Zero(6, nz_);
  I.JkT = Eigen::Matrix<double, Eigen::Dynamic, 6>::Zero(nj_, 6);
  I.coff = VecX::Zero(n_in_);
  I.lo = VecX::Zero(n_in_);
  I.hi = VecX::Zero(n_in_);
  I.row_roll.setZero(nz_);
  I.row_pitch.setZero(nz_);
  I.tmp_nv.setZero(nv_);
  z_prev_ = VecX::Zero(nz_);
  limit_scale_ = VecX::Ones(n_in_);
  if (config_.solver == WbcSolver::kJerk) jerk_ = std::make_unique<gmc::JerkLevelSolver>(nz_, n_in_, config_.jerk);
}

WholeBodyQp::~WholeBodyQp() = default;
WholeBodyQp::WholeBodyQp(WholeBodyQp&&) noexcept = default;

WbcStatus WholeBodyQp::solve(const FloatingBaseDynamics& dyn, const VecX& q, const VecX& v, const WbcReferences& ref,
                             const std::array<Mat2, 2>& ankle_jacobian, WbcOutput& out) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  if (out.v_dot.size() != nv_) out.v_dot.setZero(nv_);  // first call only (sizing)
  if (out.tau.size() != nj_) out.tau.setZero(nj_);
  out.qp_update_us = out.qp_solve_us = 0.0;
  eliminate(dyn, v, ref);
  assembleCost(dyn, q, v, ref);
  assembleConstraints(dyn, q, v, ref, ankle_jacobian);
  out.assemble_us = std::chrono::duration<double, std::micro>(Clock::now() - t_start).count();
  // Never hand non-finite data to the solver (a NaN reference, a bad state).
  if (!(allFiniteBySum(H_) && allFiniteBySum(g_) && allFiniteBySum(C_) && allFiniteBySum(l_) && allFiniteBySum(u_))) {
    fallback(v, ankle_jacobian, out);
    return out.status;
  }
  if (jerk_) {
    if (!solveJerkLevel(ref, out)) {
      fallback(v, ankle_jacobian, out);
      return out.status;
    }
    mapToTorques(dyn, ankle_jacobian, out);
    out.failures = failures_;
    out.relaxed_solves = relaxed_solves_;
    out.status = WbcStatus::kOk;
    return out.status;
  }
  bool relaxed = false;
  if (!solveWithRetries(ref, out, relaxed)) {
    restart_solver_ = true;
    fallback(v, ankle_jacobian, out);
    return out.status;
  }
  mapToTorques(dyn, ankle_jacobian, out);
  out.failures = failures_;
  if (relaxed) ++relaxed_solves_;
  out.relaxed_solves = relaxed_solves_;
  out.status = relaxed ? WbcStatus::kRelaxedLimits : WbcStatus::kOk;
  return out.status;
}

void WholeBodyQp::tiltBounds(const WbcReferences& ref, int k, double& lo, double& hi) {
  lo = std::isfinite(ref.tilt_acceleration_min[k]) ? std::max(ref.tilt_acceleration_min[k], -kInf) : -kInf;
  hi = std::isfinite(ref.tilt_acceleration_max[k]) ? std::min(ref.tilt_acceleration_max[k], kInf) : kInf;
  if (lo > hi) lo = hi = 0.5 * (lo + hi);
}

bool WholeBodyQp::tilting(const WbcReferences& ref, int k) const {
  return na_ > 0 && ref.in_contact[k] && (ref.tilt_edge[k] == SoleEdge::kToe || ref.tilt_edge[k] == SoleEdge::kHeel);
}

void WholeBodyQp::eliminate(const FloatingBaseDynamics& dyn, const VecX& v, const WbcReferences& ref) {
  Impl& I = *impl_;
  const MatX& M = dyn.massMatrix();
  const VecX& h = dyn.nonlinearEffects();
  const int nv = nv_, nz = nz_;
  const std::array<bool, 2>& in_contact = ref.in_contact;
  I.n_dep = 0;
  int i = 0;
  const auto tiltVariables = [&] {  // z[6, 6 + na): no entry of x
    for (int a = 0; a < na_; ++a) I.free_x[i++] = -1;
  };
  if (in_contact[0] || in_contact[1]) {
    // z = [v̇_base; (α_L, α_R); v̇_upper; w_right (double support) | v̇_swing leg (single support)]
    for (int a = 0; a < 6; ++a) I.free_x[i++] = a;
    tiltVariables();
    for (int u : upper_) I.free_x[i++] = u;
    const int third = (in_contact[0] && in_contact[1]) ? nv + 6 : leg_start_[in_contact[0] ? 1 : 0];
    for (int a = 0; a < 6; ++a) I.free_x[i++] = third + a;
    // contact: J_k,base v̇_base + J_k,leg v̇_leg + J̇_k v = E α_k + e  →  v̇_leg = B v̇_base + B_α α_k + b
    for (int k = 0; k < 2; ++k) {
      if (!in_contact[k]) continue;
      const Mat6X& J = dyn.contactJacobian(k);
      const Eigen::PartialPivLU<Mat6> lu(J.middleCols<6>(leg_start_[k]));
      DependentBlock& D = I.dep[I.n_dep++];
      D.row = leg_start_[k];
      D.ncols = 6 + na_;
      D.B.leftCols<6>() = -lu.solve(J.leftCols<6>());
      D.B.middleCols(6, na_).setZero();
      Vec6 rhs = dyn.contactDrift(k);
      if (tilting(ref, k)) {
        const TiltPivot& p = I.pivot[k] = tiltPivot(config_, dyn, k, ref.tilt_edge[k], v);
        D.B.col(6 + k) = lu.solve(p.E);
        rhs -= p.e;
      }
      D.b = -lu.solve(rhs);
    }
    // floating-base rows: M_b v̇ + h_b − Σ_k J_k,baseᵀ w_k = 0, solved for one wrench
    I.E.setZero();
    I.e = h.head<6>();
    I.reduce(M.topRows<6>(), 0, I.E, I.e);
    const int kw = in_contact[0] ? 0 : 1;
    if (in_contact[0] && in_contact[1]) I.E.rightCols<6>() -= dyn.contactJacobian(1).leftCols<6>().transpose();
    const Eigen::PartialPivLU<Mat6> lub(dyn.contactJacobian(kw).leftCols<6>().transpose());
    DependentBlock& W = I.dep[I.n_dep++];
    W.row = nv + 6 * kw;
    W.ncols = nz;
    W.B = lub.solve(I.E);
    W.b = lub.solve(I.e);
  } else {
    // no contact: z = [v̇_left leg; (α_L, α_R); v̇_upper; v̇_right leg], v̇_base from the base rows
    for (int a = 0; a < 6; ++a) I.free_x[i++] = leg_start_[0] + a;
    tiltVariables();
    for (int u : upper_) I.free_x[i++] = u;
    for (int a = 0; a < 6; ++a) I.free_x[i++] = leg_start_[1] + a;
    I.E.setZero();
    I.e = h.head<6>();
    I.reduce(M.topRows<6>(), 0, I.E, I.e);
    const Eigen::LLT<Mat6> llt(M.topLeftCorner<6, 6>());
    DependentBlock& D = I.dep[I.n_dep++];
    D.row = 0;
    D.ncols = nz;
    D.B = llt.solve(I.E);
    D.B = -D.B;
    D.b = -llt.solve(I.e);
  }
  std::fill(I.z_of_x.begin(), I.z_of_x.end(), -1);
  for (int k = 0; k < nz; ++k)
    if (I.free_x[k] >= 0) I.z_of_x[I.free_x[k]] = k;
}

void WholeBodyQp::assembleCost(const FloatingBaseDynamics& dyn, const VecX& q, const VecX& v, const WbcReferences& ref) {
  const WbcConfig& c = config_;
  Impl& I = *impl_;
  const int nv = nv_, nj = nj_, nz = nz_;
  // ½ Σ_i β_i ‖J_i v̇ − target_i‖² = ½ ‖Jz z + rz‖² (rows weighted by √β)
  int rows = 0;
  const auto addTask = [&](const auto& J, const auto& target, double weight) {
    if (weight <= 0.0) return;
    const int m = static_cast<int>(J.rows());
    auto Jz = I.Jz.middleRows(rows, m);
    auto rz = I.rz.segment(rows, m);
    Jz.setZero();
    rz = -target;
    I.reduce(J, 0, Jz, rz);
    const double s = std::sqrt(weight);
    Jz *= s;
    rz *= s;
    rows += m;
  };
  forEachTask(c, dyn, model_.mass(), torso_frame_id_, v, ref, J_task_, addTask);
  H_.noalias() = I.Jz.topRows(rows).transpose() * I.Jz.topRows(rows);
  g_.noalias() = I.Jz.topRows(rows).transpose() * I.rz.head(rows);
  // separable terms: regularization of v̇ and w, posture (joint space, diagonal)
  I.diag.head(nv).setConstant(c.w_accel_reg);
  I.diag.tail(12).setConstant(c.w_force_reg);
  I.lin.setZero();
  for (int j = 0; j < nj; ++j) {
    const double w_posture = postureWeight(c, ref, waist_joint_[j] != 0);
    if (!(w_posture > 0.0)) continue;
    const double a_des = postureAcceleration(c, ref, q, v, j, nj);
    I.diag[6 + j] += w_posture;
    I.lin[6 + j] = -w_posture * a_des;
  }
  for (int k = 0; k < nz; ++k) {
    if (I.free_x[k] < 0) continue;  // a tilt variable: below
    H_(k, k) += I.diag[I.free_x[k]];
    g_[k] += I.lin[I.free_x[k]];
  }
  // tilt variables: regularized as v̇; a tilting foot's task α_k = α_ref,k
  for (int k = 0; k < na_; ++k) {
    H_(6 + k, 6 + k) += c.w_accel_reg;
    const double alpha_ref = ref.tilt_acceleration_ref[k];
    if (!tilting(ref, k) || !(c.w_tilt > 0.0)) continue;
    H_(6 + k, 6 + k) += c.w_tilt;
    g_[6 + k] -= c.w_tilt * (std::isfinite(alpha_ref) ? alpha_ref : 0.0);
  }
  for (int d = 0; d < I.n_dep; ++d) {
    const DependentBlock& D = I.dep[d];
    const int n = D.ncols;
    const Vec6 dk = I.diag.segment<6>(D.row);
    const Vec6 gk = dk.cwiseProduct(D.b) + I.lin.segment<6>(D.row);
    I.tmp6.leftCols(n).noalias() = dk.asDiagonal() * D.B.leftCols(n);
    H_.topLeftCorner(n, n).noalias() += D.B.leftCols(n).transpose() * I.tmp6.leftCols(n);
    g_.head(n).noalias() += D.B.leftCols(n).transpose() * gk;
  }
}

void WholeBodyQp::assembleConstraints(const FloatingBaseDynamics& dyn, const VecX& q, const VecX& v,
                                      const WbcReferences& ref, const std::array<Mat2, 2>& ankle_jacobian) {
  const WbcConfig& c = config_;
  Impl& I = *impl_;
  const MatX& M = dyn.massMatrix();
  const VecX& h = dyn.nonlinearEffects();
  const int nv = nv_, nj = nj_;
  const bool in_contact[2] = {ref.in_contact[0], ref.in_contact[1]};
  C_.setZero();
  I.coff.setZero();
  const bool scales = jerk_ != nullptr;  // the rows' units: the jerk-level penalty only
  if (scales) limit_scale_.setOnes();  // the acceleration and tilt rows: rad/s² on one variable
  I.lo.setConstant(-kInf);
  I.hi.setConstant(kInf);
  for (int k = 0; k < 2; ++k) {
    const int r = 11 * k;
    if (!in_contact[k]) continue;  // w_k = 0; rows stay unbounded
    // R_world_contact: contact-frame component i = R.col(i)ᵀ (world vector)
    const Mat3 R = contactConstraintFrame(c, dyn.contactRotation(k));
    Eigen::Matrix<double, 11, 6> Ck;  // on w_k = [f; τ]
    Eigen::Matrix<double, 11, 1> lo, hi;
    contactRows(c, R, tilting(ref, k) ? &I.pivot[k] : nullptr, ref.normal_force_scale[k] * c.max_normal_force, Ck,
                lo, hi);
    I.reduce(Ck, nv + 6 * k, C_.middleRows(r, 11), I.coff.segment(r, 11));
    if (scales)
      for (int i = 0; i < 11; ++i) limit_scale_[r + i] = Ck.row(i).norm();
    I.lo.segment<11>(r) = lo;
    I.hi.segment<11>(r) = hi;
  }
  // torque rows: τ_j = M_(6+j) v̇ + h_(6+j) − Σ_k J_k,(6+j)ᵀ w_k
  const int rt = 22;
  I.reduce(M.bottomRows(nj), 0, C_.middleRows(rt, nj), I.coff.segment(rt, nj));
  I.coff.segment(rt, nj) += h.tail(nj);
  for (int k = 0; k < 2; ++k) {
    if (!in_contact[k]) continue;  // w_k = 0
    I.JkT = -dyn.contactJacobian(k).rightCols(nj).transpose();
    I.reduce(I.JkT, nv + 6 * k, C_.middleRows(rt, nj), I.coff.segment(rt, nj));
  }
  for (int j = 0; scales && j < nj; ++j) {  // the full-space row [M_(6+j), −J_L,(6+j)ᵀ, −J_R,(6+j)ᵀ]
    double n2 = M.row(6 + j).squaredNorm();
    for (int k = 0; k < 2; ++k)
      if (in_contact[k]) n2 += dyn.contactJacobian(k).col(6 + j).squaredNorm();
    limit_scale_[rt + j] = std::sqrt(n2);
  }
  I.lo.segment(rt, nj) = -tau_max_;
  I.hi.segment(rt, nj) = tau_max_;
  // parallel ankles: replace the (roll, pitch) rows by the two motor rows (a serial ankle keeps its joint rows)
  for (int k = 0; k < 2; ++k) {
    if (c.ankles[k].kind == AnkleKind::kSerial) continue;
    const int rr = rt + ankle_roll_[k], rp = rt + ankle_pitch_[k];
    I.row_roll = C_.row(rr);
    I.row_pitch = C_.row(rp);
    const double off_roll = I.coff[rr], off_pitch = I.coff[rp];
    const Mat2& Ja = ankle_jacobian[k];
    const double tm = c.ankles[k].motor_torque_max;
    const double scale_roll = limit_scale_[rr], scale_pitch = limit_scale_[rp];
    for (int i = 0; i < 2; ++i) {
      const int r = i == 0 ? rr : rp;
      if (scales) limit_scale_[r] = std::abs(Ja(0, i)) * scale_roll + std::abs(Ja(1, i)) * scale_pitch;
      C_.row(r) = Ja(0, i) * I.row_roll + Ja(1, i) * I.row_pitch;
      I.coff[r] = Ja(0, i) * off_roll + Ja(1, i) * off_pitch;
      I.lo[r] = -tm;
      I.hi[r] = tm;
    }
  }
  // joint position / velocity limits as acceleration bounds over the horizon T
  const int ra = rt + nj;
  for (int j = 0; j < nj; ++j) {
    double lo, hi;
    accelerationBounds(j, q, v, lo, hi);
    const int x = 6 + j, zi = I.z_of_x[x];
    if (zi >= 0) {
      C_(ra + j, zi) = 1.0;
    } else {
      for (int d = 0; d < I.n_dep; ++d) {
        const DependentBlock& D = I.dep[d];
        if (x < D.row || x >= D.row + 6) continue;
        C_.row(ra + j).head(D.ncols) = D.B.row(x - D.row).head(D.ncols);
        I.coff[ra + j] = D.b[x - D.row];
      }
    }
    I.lo[ra + j] = lo;
    I.hi[ra + j] = hi;
  }
  // a tilting foot's pitch acceleration about its edge within the references' bounds
  for (int k = 0; k < na_; ++k) {
    const int r = ra + nj + k;
    C_(r, 6 + k) = 1.0;
    if (tilting(ref, k)) tiltBounds(ref, k, I.lo[r], I.hi[r]);
  }
  for (int r = 0; r < n_in_; ++r) {
    l_[r] = I.lo[r] <= -kInf ? -kInf : I.lo[r] - I.coff[r];
    u_[r] = I.hi[r] >= kInf ? kInf : I.hi[r] - I.coff[r];
  }
}

bool WholeBodyQp::solveWithRetries(const WbcReferences& ref, WbcOutput& out, bool& relaxed) {
  using Clock = std::chrono::steady_clock;
  const auto us = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::micro>(b - a).count();
  };
  const auto t_assembled = Clock::now();
  const WbcConfig& c = config_;
  Impl& I = *impl_;
  const int nj = nj_, nz = nz_;
  auto& qp = impl_->qp;
  if (!initialized_) {
    qp.init(H_, g_, proxsuite::nullopt, proxsuite::nullopt, C_, l_, u_);  // allocates: first tick only
    initialized_ = true;
  } else {
    // Vectors go straight into ProxQP's model: its update() would copy them
    // through temporaries (heap). Matrices pass as row-major refs (no copy).
    qp.model.g = g_;
    qp.model.l = l_;
    qp.model.u = u_;
    const bool contacts_changed = ref.in_contact != impl_->last_contact || ref.tilt_edge != impl_->last_tilt;
    if (restart_solver_) {
      // Cold start: after a failure ProxQP's proximal parameters (μ, ρ) are
      // left where the failed solve drove them, and it would declare the next
      // problem infeasible at its first iteration, tick after tick.
      qp.results.cleanup(qp.settings);
    } else if (contacts_changed) {
      // z changed meaning: warm start from the previous solution in the new coordinates
      for (int k = 0; k < nz; ++k) qp.results.x[k] = I.free_x[k] >= 0 ? I.x_prev[I.free_x[k]] : 0.0;
    }
    qp.update(H_, proxsuite::nullopt, proxsuite::nullopt, proxsuite::nullopt, C_, proxsuite::nullopt,
              proxsuite::nullopt, contacts_changed || restart_solver_);
    restart_solver_ = false;
  }
  impl_->last_contact = ref.in_contact;
  impl_->last_tilt = ref.tilt_edge;
  const auto t_updated = Clock::now();
  qp.solve();
  const auto t_solved = Clock::now();
  out.qp_update_us = us(t_assembled, t_updated);
  out.qp_solve_us = us(t_updated, t_solved);
  const auto& res = qp.results;
  out.iterations = static_cast<int>(res.info.iter);
  // Solved, or stopped within accept_residual of a solution (WbcConfig::accept_residual).
  // After an infeasibility verdict ProxQP's residuals do not describe the x it
  // returns (small residuals with a torque row far outside its bound): there
  // the rows themselves are checked, each within
  // accept_residual · (1 + |bound|). Allocation-free (one row product at a time).
  const auto rows_hold = [&](const VecX& x) {
    for (int i = 0; i < n_in_; ++i) {
      const double cx = C_.row(i).dot(x);
      if (l_[i] > -kInf && cx < l_[i] - c.accept_residual * (1.0 + std::abs(l_[i]))) return false;
      if (u_[i] < kInf && cx > u_[i] + c.accept_residual * (1.0 + std::abs(u_[i]))) return false;
    }
    return true;
  };
  const auto usable = [&](const proxsuite::proxqp::Results<double>& r) {
    using proxsuite::proxqp::QPSolverOutput;
    if (!r.x.allFinite()) return false;
    if (r.info.status == QPSolverOutput::PROXQP_SOLVED) return true;
    if (r.info.pri_res > c.accept_residual || r.info.dua_res > c.accept_residual) return false;
    const bool verdict = r.info.status == QPSolverOutput::PROXQP_PRIMAL_INFEASIBLE ||
                         r.info.status == QPSolverOutput::PROXQP_DUAL_INFEASIBLE;
    return !verdict || rows_hold(r.x);
  };
  bool solved = usable(res);
  relaxed = false;
  if (!solved) {
    // The joint position/velocity limits, taken as acceleration bounds over the
    // horizon, can contradict contact + torque limits together (e.g. a knee
    // running into its non-singular bound while the foot rolls onto its toe).
    // Those bounds are a prevention, the rest is physics and hardware: solve
    // once more with them relaxed to ±max_joint_acceleration. (Within the
    // iteration budget an infeasible problem usually ends as "max iterations"
    // rather than "primal infeasible", so any failure gets the second try.)
    const int ra = 22 + nj;
    const double amax = c.max_joint_acceleration;
    for (int j = 0; j < nj; ++j) {
      l_[ra + j] = -amax - I.coff[ra + j];
      u_[ra + j] = amax - I.coff[ra + j];
    }
    qp.model.l = l_;
    qp.model.u = u_;
    qp.results.cleanup(qp.settings);  // cold start (see restart_solver_ above)
    qp.update(H_, proxsuite::nullopt, proxsuite::nullopt, proxsuite::nullopt, C_, proxsuite::nullopt,
              proxsuite::nullopt, false);
    qp.solve();
    out.iterations += static_cast<int>(res.info.iter);
    solved = usable(res);
    relaxed = solved;
  }
  return solved && expandSolution(res.x, ref, out);
}

bool WholeBodyQp::expandSolution(const VecX& z, const WbcReferences& ref, WbcOutput& out) {
  Impl& I = *impl_;
  I.x.setZero();
  for (int k = 0; k < nz_; ++k)
    if (I.free_x[k] >= 0) I.x[I.free_x[k]] = z[k];
  for (int k = 0; k < 2; ++k) out.tilt_acceleration[k] = tilting(ref, k) ? z[6 + k] : 0.0;
  for (int d = 0; d < I.n_dep; ++d) {
    const DependentBlock& D = I.dep[d];
    I.x.segment<6>(D.row).noalias() = D.B.leftCols(D.ncols) * z.head(D.ncols);
    I.x.segment<6>(D.row) += D.b;
  }
  return I.x.allFinite();
}

bool WholeBodyQp::solveJerkLevel(const WbcReferences& ref, WbcOutput& out) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  Impl& I = *impl_;
  // The previous tick's solution in this tick's z (the meaning of z changes at contact switches: the entries
  // that were dependent start from zero, as ProxQP's warm start does).
  for (int k = 0; k < nz_; ++k) z_prev_[k] = I.free_x[k] >= 0 ? I.x_prev[I.free_x[k]] : 0.0;
  for (int k = 0; k < na_; ++k) z_prev_[6 + k] = tilting(ref, k) ? tilt_prev_[k] : 0.0;
  const bool ok = jerk_->solve(H_, g_, C_, l_, u_, z_prev_, limit_scale_);
  out.qp_solve_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  out.iterations = jerk_->passes();
  out.limit_violations = jerk_->violatedRows();
  out.limit_violation_max = jerk_->maxViolation();
  if (!ok || !expandSolution(jerk_->solution(), ref, out)) return false;
  for (int k = 0; k < 2; ++k) tilt_prev_[k] = out.tilt_acceleration[k];
  return true;
}

void WholeBodyQp::mapToTorques(const FloatingBaseDynamics& dyn, const std::array<Mat2, 2>& ankle_jacobian,
                               WbcOutput& out) {
  const WbcConfig& c = config_;
  Impl& I = *impl_;
  const MatX& M = dyn.massMatrix();
  const VecX& h = dyn.nonlinearEffects();
  const int nv = nv_, nj = nj_;
  I.x_prev = I.x;

  out.v_dot = I.x.head(nv);
  for (int k = 0; k < 2; ++k) out.wrench[k] = I.x.segment<6>(nv + 6 * k);
  VecX& gen = impl_->tmp_nv;  // generalized force M v̇ + h − Σ J_kᵀ w_k
  gen.noalias() = M * out.v_dot;
  gen += h;
  for (int k = 0; k < 2; ++k) gen.noalias() -= dyn.contactJacobian(k).transpose() * out.wrench[k];
  out.tau = gen.tail(nj);
  // The solver meets the limits to eps_abs; clip so that no command ever exceeds them.
  for (int j = 0; j < nj; ++j) out.tau[j] = std::clamp(out.tau[j], -tau_max_[j], tau_max_[j]);
  for (int k = 0; k < 2; ++k) {
    if (c.ankles[k].kind == AnkleKind::kSerial) {  // its motors are the joints, clipped above
      out.ankle_motor_torque[k] = Vec2(out.tau[ankle_roll_[k]], out.tau[ankle_pitch_[k]]);
      continue;
    }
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
}

// ------------------------------------------------------------------ reference (full space)
// The formulation before the elimination, kept verbatim as the reference the
// tests compare the reduced solve against. Not RT-safe.
void WholeBodyQp::assembleFullSpace(const FloatingBaseDynamics& dyn, const VecX& q, const VecX& v,
                                    const WbcReferences& ref, const std::array<Mat2, 2>& ankle_jacobian,
                                    WbcFullSpaceQp& qp) const {
  const WbcConfig& c = config_;
  const MatX& M = dyn.massMatrix();
  const VecX& h = dyn.nonlinearEffects();
  const int nv = nv_, nj = nj_, nx = nx_;
  MatX& H = qp.H;
  VecX& g = qp.g;
  H = MatX::Zero(nx, nx);
  g = VecX::Zero(nx);
  H.diagonal().head(nv).setConstant(c.w_accel_reg);
  H.diagonal().tail(12).setConstant(c.w_force_reg);
  const auto addTask = [&](const auto& J, const auto& target, double weight) {
    if (weight <= 0.0) return;
    H.topLeftCorner(nv, nv) += weight * J.transpose() * J;
    g.head(nv) -= weight * J.transpose() * target;
  };
  Mat6X J_torso = Mat6X::Zero(6, nv);
  forEachTask(c, dyn, model_.mass(), torso_frame_id_, v, ref, J_torso, addTask);
  for (int j = 0; j < nj; ++j) {
    const double w_posture = postureWeight(c, ref, waist_joint_[j] != 0);
    if (!(w_posture > 0.0)) continue;
    const double a_des = postureAcceleration(c, ref, q, v, j, nj);
    H(6 + j, 6 + j) += w_posture;
    g[6 + j] -= w_posture * a_des;
  }
  // the tilt variables' rows in v̇ (α = t v̇ + o), for their bounds below
  MatX tilt_rows = MatX::Zero(2, nx);
  Vec2 tilt_offset = Vec2::Zero();
  // equalities
  MatX& A = qp.A;
  VecX& b = qp.b;
  A = MatX::Zero(kNumEq, nx);
  b = VecX::Zero(kNumEq);
  A.topLeftCorner(6, nv) = M.topRows<6>();
  for (int k = 0; k < 2; ++k) A.block(0, nv + 6 * k, 6, 6) = -dyn.contactJacobian(k).leftCols<6>().transpose();
  b.head<6>() = -h.head<6>();
  for (int k = 0; k < 2; ++k) {
    const int r = 6 + 6 * k;
    if (!ref.in_contact[k]) {
      A.block(r, nv + 6 * k, 6, 6).setIdentity();
    } else if (!tilting(ref, k)) {
      A.block(r, 0, 6, nv) = dyn.contactJacobian(k);
      b.segment<6>(r) = -dyn.contactDrift(k);
    } else {
      // J v̇ + J̇ v = E α + e with α free: the five rows ⊥ E (the sixth row 0 = 0), and
      // α = Eᵀ(J v̇ + J̇ v − e) / |E|² in the cost (regularized as v̇, the tilt task)
      const TiltPivot p = tiltPivot(c, dyn, k, ref.tilt_edge[k], v);
      const Eigen::HouseholderQR<Vec6> qr(p.E);  // Q's first column ∥ E, the other five span E⊥
      const Mat6 Q = qr.householderQ();
      const Eigen::Matrix<double, 5, 6> N = Q.rightCols<5>().transpose();
      A.block(r, 0, 5, nv) = N * dyn.contactJacobian(k);
      b.segment<5>(r) = N * (p.e - dyn.contactDrift(k));
      const double n2 = p.E.squaredNorm();
      const Eigen::RowVectorXd t = p.E.transpose() * dyn.contactJacobian(k) / n2;
      const double o = p.E.dot(dyn.contactDrift(k) - p.e) / n2;
      const double alpha_ref = std::isfinite(ref.tilt_acceleration_ref[k]) ? ref.tilt_acceleration_ref[k] : 0.0;
      const double w = c.w_accel_reg + c.w_tilt;
      H.topLeftCorner(nv, nv) += w * t.transpose() * t;
      g.head(nv) += t.transpose() * (w * o - c.w_tilt * alpha_ref);
      tilt_rows.row(k).head(nv) = t;
      tilt_offset[k] = o;
    }
  }
  // inequalities
  MatX& C = qp.C;
  C = MatX::Zero(n_in_, nx);
  qp.l = VecX::Constant(n_in_, -kInf);
  qp.u = VecX::Constant(n_in_, kInf);
  VecX& l = qp.l;
  VecX& u = qp.u;
  for (int k = 0; k < 2; ++k) {
    const int r = 11 * k;
    if (!ref.in_contact[k]) continue;
    const bool tilt = tilting(ref, k);
    const TiltPivot p = tilt ? tiltPivot(c, dyn, k, ref.tilt_edge[k], v) : TiltPivot{};
    Eigen::Matrix<double, 11, 6> Ck;
    Eigen::Matrix<double, 11, 1> lo, hi;
    contactRows(c, contactConstraintFrame(c, dyn.contactRotation(k)), tilt ? &p : nullptr,
                ref.normal_force_scale[k] * c.max_normal_force, Ck, lo, hi);
    C.block<11, 6>(r, nv + 6 * k) = Ck;
    l.segment<11>(r) = lo;
    u.segment<11>(r) = hi;
  }
  const int rt = 22;
  for (int j = 0; j < nj; ++j) {
    C.block(rt + j, 0, 1, nv) = M.row(6 + j);
    for (int k = 0; k < 2; ++k) C.block<1, 6>(rt + j, nv + 6 * k) = -dyn.contactJacobian(k).col(6 + j).transpose();
    l[rt + j] = -tau_max_[j] - h[6 + j];
    u[rt + j] = tau_max_[j] - h[6 + j];
  }
  for (int k = 0; k < 2; ++k) {
    if (c.ankles[k].kind == AnkleKind::kSerial) continue;
    const int rr = rt + ankle_roll_[k], rp = rt + ankle_pitch_[k];
    const Eigen::RowVectorXd row_roll = C.row(rr), row_pitch = C.row(rp);
    const double h_roll = h[6 + ankle_roll_[k]], h_pitch = h[6 + ankle_pitch_[k]];
    const Mat2& Ja = ankle_jacobian[k];
    const double tm = c.ankles[k].motor_torque_max;
    for (int i = 0; i < 2; ++i) {
      const int r = i == 0 ? rr : rp;
      C.row(r) = Ja(0, i) * row_roll + Ja(1, i) * row_pitch;
      const double offset = Ja(0, i) * h_roll + Ja(1, i) * h_pitch;
      l[r] = -tm - offset;
      u[r] = tm - offset;
    }
  }
  const int ra = rt + nj;
  for (int j = 0; j < nj; ++j) {
    double lo, hi;
    accelerationBounds(j, q, v, lo, hi);
    C(ra + j, 6 + j) = 1.0;
    l[ra + j] = lo;
    u[ra + j] = hi;
  }
  for (int k = 0; k < na_; ++k) {
    if (!tilting(ref, k)) continue;
    double lo, hi;
    tiltBounds(ref, k, lo, hi);
    const int r = ra + nj + k;
    C.row(r) = tilt_rows.row(k);
    l[r] = lo <= -kInf ? -kInf : lo - tilt_offset[k];
    u[r] = hi >= kInf ? kInf : hi - tilt_offset[k];
  }
}

void WholeBodyQp::accelerationBounds(int j, const VecX& q, const VecX& v, double& lo, double& hi) const {
  // Position and velocity limits reachable within the horizon T at constant
  // acceleration, capped by the acceleration limit.
  const double T = config_.limit_horizon, amax = config_.max_joint_acceleration;
  const double qj = q[7 + j], vj = v[6 + j];
  const double lo_pv = std::max(2.0 * (q_lo_[j] - qj - vj * T) / (T * T), (-v_max_[j] - vj) / T);
  const double hi_pv = std::min(2.0 * (q_hi_[j] - qj - vj * T) / (T * T), (v_max_[j] - vj) / T);
  lo = std::max(lo_pv, -amax);
  hi = std::min(hi_pv, amax);
  if (lo > hi) lo = hi = std::clamp(0.5 * (lo_pv + hi_pv), -amax, amax);  // conflicting: brake as well as allowed
}

bool WholeBodyQp::solveFullSpace(const WbcFullSpaceQp& fqp, double eps_abs, int max_iterations, VecX& x) {
  const int n = static_cast<int>(fqp.H.rows());
  proxsuite::proxqp::dense::QP<double> qp(n, static_cast<int>(fqp.A.rows()), static_cast<int>(fqp.C.rows()));
  qp.settings.eps_abs = eps_abs;
  qp.settings.eps_rel = 0.0;
  qp.settings.max_iter = max_iterations;
  qp.settings.verbose = false;
  const RowMatX H = fqp.H, A = fqp.A, C = fqp.C;
  qp.init(H, fqp.g, A, fqp.b, C, fqp.l, fqp.u);
  qp.solve();
  x = qp.results.x;
  return qp.results.info.status == proxsuite::proxqp::QPSolverOutput::PROXQP_SOLVED && x.allFinite();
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
    if (c.ankles[k].kind == AnkleKind::kSerial) {
      out.ankle_motor_torque[k] = Vec2(out.tau[ankle_roll_[k]], out.tau[ankle_pitch_[k]]);
      continue;
    }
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
  out.tilt_acceleration = {0.0, 0.0};
  tau_prev_ = out.tau;
  out.failures = ++failures_;
  out.status = WbcStatus::kFallback;
}

}  // namespace poise
