// MomentumCoordination — see the header for the three stages. This TU holds
// the small stage-3 QP (ProxQP dense); Pinocchio is reached through
// FloatingBaseDynamics only.
#include "poise/control/momentum/momentum_coordination.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include "poise/common/proxqp_dense.hpp"  // before any other proxsuite header

#include "poise/common/config_error.hpp"
#include "poise/control/balance/balance_indicators.hpp"

namespace poise {

bool boxQpInteriorSolution(MatX& H, const VecX& g, const VecX& lo, const VecX& hi, VecX& x) {
  const Eigen::LLT<Eigen::Ref<MatX>> llt(H);  // in place: no allocation
  if (llt.info() != Eigen::Success) return false;
  x = -g;
  llt.solveInPlace(x);
  if (!x.allFinite()) return false;
  return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
}

void MomentumCoordinationConfig::validate() const { checkRanges("MomentumCoordinationConfig", *this); }

struct MomentumCoordination::Qp {
  // Row-major: ProxQP's MatRef layout, so no conversion temporaries (heap).
  using RowMatX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  explicit Qp(int n) : qp(n, 0, n), H(RowMatX::Zero(n, n)), g(VecX::Zero(n)), C(RowMatX::Identity(n, n)),
                       lo(VecX::Zero(n)), hi(VecX::Zero(n)), factor(MatX::Zero(n, n)), x(VecX::Zero(n)) {}
  proxsuite::proxqp::dense::QP<double> qp;
  RowMatX H;
  VecX g;
  RowMatX C;
  VecX lo, hi;
  MatX factor;  // H, then its Cholesky factor (boxQpInteriorSolution)
  VecX x;       // this tick's solution
  bool initialized{false};
};

MomentumCoordination::MomentumCoordination(const RobotModel& model, const MomentumCoordinationConfig& config,
                                           const WbcConfig& wbc)
    : model_(model), config_(config), wbc_(wbc) {
  config_.validate();
  const int nv = model.nv();
  is_selected_.assign(nv, 0);
  for (const std::string& name : config_.joints) {
    int j = -1;
    try {
      j = model.jointIndex(name);
    } catch (const std::exception&) {
      throw std::invalid_argument("MomentumCoordinationConfig.joints: unknown joint '" + name +
                                  "' (expected control-model joint names)");
    }
    if (is_selected_[6 + j])
      throw std::invalid_argument("MomentumCoordinationConfig.joints: '" + name + "' is listed twice");
    is_selected_[6 + j] = 1;
    selected_.push_back(j);
  }
  const int n = numSelectedJoints();
  A_sel_ = Mat3X::Zero(3, n);
  v_ref_sel_ = VecX::Zero(n);
  state_.joint_velocity = VecX::Zero(n);
  if (n > 0) {
    qp_ = std::make_unique<Qp>(n);
    const VecX& v_max = model.jointVelocityLimits();
    for (int i = 0; i < n; ++i) {
      const double vm = v_max[selected_[i]] > 0.0 ? v_max[selected_[i]] : 10.0;
      qp_->lo[i] = -config_.velocity_limit_fraction * vm;
      qp_->hi[i] = config_.velocity_limit_fraction * vm;
    }
    auto& s = qp_->qp.settings;
    s.eps_abs = 1e-8;
    s.eps_rel = 0.0;
    s.max_iter = 100;
    s.verbose = false;
    s.initial_guess = proxsuite::proxqp::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT;
    qp_->H.setIdentity();
    qp_->qp.init(qp_->H, qp_->g, proxsuite::nullopt, proxsuite::nullopt, qp_->C, qp_->lo, qp_->hi);  // allocates here
    qp_->initialized = true;
  }
}

MomentumCoordination::~MomentumCoordination() = default;
MomentumCoordination::MomentumCoordination(MomentumCoordination&&) noexcept = default;

void MomentumCoordination::update(const FloatingBaseDynamics& dyn, const VecX& v, WbcReferences& ref) {
  const MomentumCoordinationConfig& c = config_;
  const double m = model_.mass(), g = model_.gravity();
  const Vec3 l = dyn.centroidalMomentum().tail<3>();
  MomentumCoordinationState& st = state_;

  if (!c.enabled) {
    ref.l_dot_com = (-c.momentum_damping * l).cwiseMax(-c.max_rate).cwiseMin(c.max_rate);
    st.l_dot_ref = ref.l_dot_com;
    st.hip_strategy = false;
    return;
  }

  // ---- the virtual foot frame: middle of the soles in contact, their mean yaw
  Vec3 o = Vec3::Zero();
  double cos_sum = 0.0, sin_sum = 0.0;
  int n_contact = 0;
  for (int k = 0; k < 2; ++k) {
    if (!ref.in_contact[k]) continue;
    o += dyn.contactPosition(k);
    const Mat3& R = dyn.contactRotation(k);
    cos_sum += R(0, 0);
    sin_sum += R(1, 0);
    ++n_contact;
  }
  if (n_contact == 0) {  // flight: nothing to push against, only damp the momentum
    ref.l_dot_com = (-c.momentum_damping * l).cwiseMax(-c.max_rate).cwiseMin(c.max_rate);
    st.l_dot_ref = ref.l_dot_com;
    st.hip_strategy = false;
    return;
  }
  o /= n_contact;
  const double yaw = std::atan2(sin_sum, cos_sum);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  auto toV = [&](const Vec3& w) { return Vec3(cy * w.x() + sy * w.y(), -sy * w.x() + cy * w.y(), w.z()); };
  auto fromV = [&](const Vec3& w) { return Vec3(cy * w.x() - sy * w.y(), sy * w.x() + cy * w.y(), w.z()); };
  st.p_virtual_foot = o;

  // ---- stage 1: dynamic ankle torque at o, from the CoM law of the WBC
  const Vec3 p_com = dyn.comPosition(), v_com = dyn.comVelocity();
  const Vec3 a_des = comAccelerationDemand(wbc_, ref, p_com, v_com);
  const Vec3 r_V = toV(p_com - o);
  const Vec3 a_V = toV(a_des);
  const Vec3 tau_v = r_V.cross(m * a_V);                  // A_d⁻ᵀ (w_c^ff − w_g), moment part
  const Vec3 tau_g = r_V.cross(Vec3(0.0, 0.0, m * g));    // static moment of the weight's support
  st.tau_v = tau_v.head<2>();
  st.tau_static = tau_g.head<2>();

  // moment range of the feet about o: CoP inside the soles' box (V axes) × f_z
  double x_lo = 1e9, x_hi = -1e9, y_lo = 1e9, y_hi = -1e9;
  const WbcSole& sole = wbc_.sole;
  const double margin = wbc_.cop_margin;
  for (int k = 0; k < 2; ++k) {
    if (!ref.in_contact[k]) continue;
    const auto corners = soleCorners(dyn.contactPosition(k), dyn.contactRotation(k), sole.toe - margin,
                                     sole.heel - margin, sole.half_width - margin);
    for (const Vec2& p : corners) {
      const Vec3 d = toV(Vec3(p.x() - o.x(), p.y() - o.y(), 0.0));
      x_lo = std::min(x_lo, d.x());
      x_hi = std::max(x_hi, d.x());
      y_lo = std::min(y_lo, d.y());
      y_hi = std::max(y_hi, d.y());
    }
  }
  const double f_z = std::max(0.0, m * (a_V.z() + g));
  // n_x = (p − o)_y f_z, n_y = −(p − o)_x f_z
  st.threshold_lo = c.threshold_ratio * f_z * Vec2(y_lo, -x_hi);
  st.threshold_hi = c.threshold_ratio * f_z * Vec2(y_hi, -x_lo);
  for (int i = 0; i < 2; ++i)
    st.tau_ankle[i] = std::clamp(st.tau_v[i], st.threshold_lo[i] - st.tau_static[i],
                                 std::max(st.threshold_lo[i], st.threshold_hi[i]) - st.tau_static[i]);
  st.tau_hip = st.tau_v - st.tau_ankle;
  st.hip_strategy = st.tau_hip.cwiseAbs().maxCoeff() > 0.0;

  // ---- stage 2: reference centroidal angular-momentum rate
  const Vec3 l_dot_hip = fromV(Vec3(-st.tau_hip.x(), -st.tau_hip.y(), 0.0));
  ref.l_dot_com = (l_dot_hip - c.momentum_damping * l).cwiseMax(-c.max_rate).cwiseMin(c.max_rate);
  st.l_dot_ref = ref.l_dot_com;
  st.l_ref = l + c.horizon * ref.l_dot_com;
  distribute(dyn, v, ref);
}

void MomentumCoordination::follow(const FloatingBaseDynamics& dyn, const VecX& v, WbcReferences& ref,
                                  const Vec3& l_dot_ref) {
  MomentumCoordinationState& st = state_;
  const Vec3 l = dyn.centroidalMomentum().tail<3>();
  ref.l_dot_com = l_dot_ref;
  st.l_dot_ref = l_dot_ref;
  st.tau_v.setZero();
  st.tau_static.setZero();
  st.tau_ankle.setZero();
  st.tau_hip.setZero();
  st.threshold_lo.setZero();
  st.threshold_hi.setZero();
  st.hip_strategy = false;
  st.l_ref = l + config_.horizon * l_dot_ref;
  if (config_.enabled) distribute(dyn, v, ref);
}

void MomentumCoordination::distribute(const FloatingBaseDynamics& dyn, const VecX& v, WbcReferences& ref) {
  // ---- stage 3: selected joint velocities that carry l_ref
  const MomentumCoordinationConfig& c = config_;
  MomentumCoordinationState& st = state_;
  const Vec3 l = dyn.centroidalMomentum().tail<3>();
  const int n = numSelectedJoints();
  if (n == 0) return;
  const int nj = model_.numJoints();
  if (ref.v_posture.size() != nj) ref.v_posture = VecX::Zero(nj);  // first tick only (sizing)
  // regularized toward the posture's velocity reference (zero standing; the arm swing walking)
  for (int i = 0; i < n; ++i) v_ref_sel_[i] = ref.v_posture[selected_[i]];
  const Mat6X& A_g = dyn.centroidalMomentumMatrix();
  Qp& q = *qp_;
  // δ_m = A_a ẋ_a + A_u ẋ_u − l_ref with A_u ẋ_u = l − A_a v_a (the others keep their velocity)
  Vec3 offset = l - st.l_ref;
  for (int i = 0; i < n; ++i) {
    A_sel_.col(i) = A_g.block<3, 1>(3, 6 + selected_[i]);
    offset.noalias() -= A_sel_.col(i) * v[6 + selected_[i]];
  }
  q.H.noalias() = c.q_momentum * A_sel_.transpose() * A_sel_;
  q.H.diagonal().array() += c.q_posture;
  q.g.noalias() = c.q_momentum * A_sel_.transpose() * offset;
  q.g.noalias() -= c.q_posture * v_ref_sel_;
  bool ok = q.H.allFinite() && q.g.allFinite();
  q.factor = q.H;
  if (ok && boxQpInteriorSolution(q.factor, q.g, q.lo, q.hi, q.x)) {
    // exact, no bound active; ProxQP's next warm start begins here
    q.qp.results.x = q.x;
    q.qp.results.z.setZero();
  } else if (ok) {
    q.qp.model.g = q.g;
    q.qp.update(q.H, proxsuite::nullopt, proxsuite::nullopt, proxsuite::nullopt, proxsuite::nullopt,
                proxsuite::nullopt, proxsuite::nullopt, false);
    q.qp.solve();
    ok = q.qp.results.info.status == proxsuite::proxqp::QPSolverOutput::PROXQP_SOLVED && q.qp.results.x.allFinite();
    if (ok) q.x = q.qp.results.x;
  }
  if (ok) {
    st.joint_velocity = q.x.cwiseMax(q.lo).cwiseMin(q.hi);
  } else {
    st.joint_velocity = v_ref_sel_;
    ++st.qp_failures;
    q.qp.results.cleanup(q.qp.settings);  // cold start: no bad iterate, no stale proximal parameters
    q.qp.results.z.setZero();
  }
  st.qp_ok = ok;
  for (int i = 0; i < n; ++i) ref.v_posture[selected_[i]] = st.joint_velocity[i];
}

}  // namespace poise
