// LipmMpc — see the header for the model, the cost, the DCM decision
// variables and the constraints. This is the planning layer's one ProxQP
// translation unit (no Pinocchio header here).
#include "poise/planning/lipm_mpc.hpp"

#include "poise/common/config_error.hpp"
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "poise/common/proxqp_dense.hpp"  // before any other proxsuite header

namespace poise {

// ---------------------------------------------------------------- the LIPM

double lipmOmega(double gravity, double z_com) { return std::sqrt(gravity / z_com); }

Mat2 lipmA(double omega, double t) {
  const double ch = std::cosh(omega * t), sh = std::sinh(omega * t);
  Mat2 A;
  A << ch, sh / omega, omega * sh, ch;
  return A;
}

Vec2 lipmB(double omega, double t) {
  return Vec2(1.0 - std::cosh(omega * t), -omega * std::sinh(omega * t));
}

Vec2 lipmInStep(double omega, const Vec2& x0, double p_zmp, double t) {
  // c(t) = p + (c0 − p) cosh ωt + ċ0 sinh ωt / ω  (= A(t) x0 + B(t) p)
  const double ch = std::cosh(omega * t), sh = std::sinh(omega * t);
  const double e = x0[0] - p_zmp;
  return Vec2(p_zmp + e * ch + x0[1] * sh / omega, omega * e * sh + x0[1] * ch);
}

void LipmPlan::resize(int n) {
  footsteps_world.setZero(n, 2);
  nominal_world.setZero(n, 2);
  footstep_yaw.setZero(n);
  footstep_side.setZero(n);
  com_position_world.setZero(n + 1, 2);
  com_velocity_world.setZero(n + 1, 2);
}

bool LipmPlan::sizedFor(int n) const noexcept {
  return footsteps_world.rows() == n && nominal_world.rows() == n && footstep_yaw.size() == n &&
         footstep_side.size() == n && com_position_world.rows() == n + 1 && com_velocity_world.rows() == n + 1;
}

void LipmPlan::sample(double t, Vec2& c_out, Vec2& v_out, Vec2& p_out) const {
  const int n = static_cast<int>(footsteps_world.rows());
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, time_remaining + n * step_duration);
  Vec2 c0 = c_com_world, v0 = v_com_world, p = p_stance_world;
  double dt = t;
  if (t > time_remaining && n > 0) {
    const int k = std::min(n - 1, static_cast<int>((t - time_remaining) / step_duration));  // step k + 1 in stance
    const int boundary = k;  // row k: the start of step k + 1
    c0 = com_position_world.row(boundary).transpose();
    v0 = com_velocity_world.row(boundary).transpose();
    p = footsteps_world.row(k).transpose();
    dt = t - time_remaining - k * step_duration;
  }
  for (int a = 0; a < 2; ++a) {
    const Vec2 x = lipmInStep(omega, Vec2(c0[a], v0[a]), p[a], dt);
    c_out[a] = x[0];
    v_out[a] = x[1];
  }
  p_out = p;
}

// ---------------------------------------------------------------- configuration

namespace {

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}


Vec2 rotate(double yaw, const Vec2& v) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return Vec2(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

Vec2 lateralAxis(double yaw) { return Vec2(-std::sin(yaw), std::cos(yaw)); }

int sideSign(FootSide s) { return static_cast<int>(s); }

}  // namespace

void LipmMpcConfig::validate() const {
  constexpr const char* kOwner = "LipmMpcConfig";
  checkRanges(kOwner, *this);
  requireConfig(max_step_width > min_step_width, kOwner, "max_step_width", max_step_width,
          "a finite value > min_step_width = " + num(min_step_width) + " m");
  requireConfig(step_width >= min_step_width && step_width <= max_step_width, kOwner, "step_width", step_width,
          "in [min_step_width, max_step_width] = [" + num(min_step_width) + ", " + num(max_step_width) + "] m");
  requireConfig(velocity_cost == VelocityCost::kStepAverage || velocity_cost == VelocityCost::kBoundary, kOwner,
                "velocity_cost",
          static_cast<int>(velocity_cost), "kStepAverage (0) or kBoundary (1)");
  requireConfig(command_saturation > 0.0 && command_saturation < planned_step_fraction, kOwner, "command_saturation",
          command_saturation, "in (0, planned_step_fraction = " + num(planned_step_fraction) +
                                  ") (a change of command uses the reach between them)");
}

// ---------------------------------------------------------------- the QP

struct LipmMpc::Qp {
  // Row-major: ProxQP's MatRef layout, so no conversion temporaries (heap).
  using RowMatX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  explicit Qp(int n) : qp(n, 0, n), H(RowMatX::Zero(n, n)), C(RowMatX::Zero(n, n)), g(VecX::Zero(n)),
                       lo(VecX::Zero(n)), hi(VecX::Zero(n)) {}
  proxsuite::proxqp::dense::QP<double> qp;
  RowMatX H, C;
  VecX g, lo, hi;
};

LipmMpc::LipmMpc(const LipmMpcConfig& config) : config_(config) {
  limits_ = WalkCommandLimits::fromMpcConfig(config_);  // validates config_
  const int N = config_.horizon_steps;
  const double T = config_.step_duration;
  omega_ = lipmOmega(config_.gravity, config_.z_com);
  growth_ = std::exp(omega_ * T);
  const double E = growth_, decay = 1.0 / E;

  // Rows over [d_1 … d_N, ξ_1, ζ_1] (one axis): footsteps, ζ, c and ċ at the boundaries.
  const int nc = N + 2, iXi = N, iZeta = N + 1;
  MatX P = MatX::Zero(N, nc), V = MatX::Zero(N, nc);
  MatX zeta = MatX::Zero(N + 1, nc), pos = MatX::Zero(N + 1, nc), vel = MatX::Zero(N + 1, nc);
  zeta(0, iZeta) = 1.0;
  pos(0, iXi) = pos(0, iZeta) = 0.5;  // c_1 = (ξ_1 + ζ_1) / 2
  vel(0, iXi) = 0.5 * omega_;
  vel(0, iZeta) = -0.5 * omega_;
  for (int k = 0; k < N; ++k) {  // step k + 1: ξ_{k+1} → d_k = ξ_{k+2}
    P(k, k) = -1.0 / (E - 1.0);
    P(k, k == 0 ? iXi : k - 1) += E / (E - 1.0);
    zeta.row(k + 1) = decay * zeta.row(k) + (1.0 - decay) * P.row(k);
    pos.row(k + 1) = 0.5 * zeta.row(k + 1);
    pos(k + 1, k) += 0.5;
    vel.row(k + 1) = -0.5 * omega_ * zeta.row(k + 1);
    vel(k + 1, k) += 0.5 * omega_;
    if (config_.velocity_cost == VelocityCost::kStepAverage)
      V.row(k) = (pos.row(k + 1) - pos.row(k)) / T;
    else
      V.row(k) = vel.row(k + 1);
  }
  G_v_ = V.leftCols(N);
  F_v_ = V.rightCols(2);
  M_ = P.leftCols(N);
  F_p_ = P.rightCols(2);
  v_ref_ = MatX::Zero(N, 2);
  residual_ = VecX::Zero(N);

  plan_.omega = omega_;
  plan_.step_duration = T;
  plan_.time_remaining = T;
  plan_.resize(N);

  // The QP: H constant (block-diagonal, the same block per axis); C, l, u and
  // g are rewritten each solve. Initialized here on standing-still data, so
  // that the preconditioner sees the real constraint structure.
  const int n = 2 * N;
  qp_ = std::make_unique<Qp>(n);
  const MatX H1 = config_.q_velocity * G_v_.transpose() * G_v_ + config_.r_zmp * M_.transpose() * M_;
  qp_->H.topLeftCorner(N, N) = H1;
  qp_->H.bottomRightCorner(N, N) = H1;
  auto& s = qp_->qp.settings;
  s.eps_abs = config_.qp_eps_abs;
  s.eps_rel = 0.0;
  s.max_iter = config_.qp_max_iter;
  s.verbose = false;
  // Residuals alone do not check complementarity: a warm start whose shifted
  // multipliers sit on a row that is no longer active can pass them away
  // from the optimum (footsteps off by mm after a step switch). The
  // duality gap closes that.
  s.check_duality_gap = true;
  s.eps_duality_gap_abs = 100.0 * config_.qp_eps_abs;  // the gap is a product of x and the residuals
  s.eps_duality_gap_rel = 0.0;
  s.initial_guess = config_.warm_start ? proxsuite::proxqp::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT
                                       : proxsuite::proxqp::InitialGuessStatus::NO_INITIAL_GUESS;
  LipmMpcInput rest;
  rest.time_remaining = T;
  buildNominal(rest);
  buildConstraints(rest);
  qp_->qp.init(qp_->H, qp_->g, proxsuite::nullopt, proxsuite::nullopt, qp_->C, qp_->lo, qp_->hi);  // allocates here
  qp_->qp.results.x.setZero();
  qp_->qp.results.z.setZero();
  projectNominal(rest);
  predictCom(false);
  plan_.status = LipmMpcStatus::kInvalidInput;  // nothing solved yet
}

LipmMpc::~LipmMpc() = default;
LipmMpc::LipmMpc(LipmMpc&&) noexcept = default;
LipmMpc& LipmMpc::operator=(LipmMpc&&) noexcept = default;

// Nominal footsteps, headings, sides and velocity references (header
// comment). Needs xi_1_: the first nominal foot is placed at the periodic
// gait's offset from the DCM.
void LipmMpc::buildNominal(const LipmMpcInput& in) {
  const int N = config_.horizon_steps;
  const double T = config_.step_duration, w = config_.step_width;
  const int s0 = sideSign(in.stance_side);
  const double half = 0.5 * omega_ * T;
  const double coth_m1 = 1.0 / std::tanh(half) - 1.0, one_m_tanh = 1.0 - std::tanh(half);
  // the command the references use: saturated to the periodic gaits the bounds allow (walk_command.hpp)
  WalkCommand cmd;
  saturateWalkCommand(limits_, WalkCommand{in.v_cmd_heading.x(), in.v_cmd_heading.y(), in.yaw_rate_cmd}, cmd);
  const Vec2 v_cmd(cmd.forward, cmd.lateral);
  const double yaw_rate = cmd.yaw_rate;
  plan_.v_cmd_heading = v_cmd;
  plan_.yaw_rate_cmd = yaw_rate;
  Vec2 centre = Vec2::Zero();
  for (int k = 1; k <= N; ++k) {
    const double yaw_prev = in.stance_yaw + (k - 1) * yaw_rate * T;
    const double yaw = in.stance_yaw + k * yaw_rate * T;
    const int side = (k % 2 == 0) ? s0 : -s0;
    if (k == 1) {
      // ξ_1 − p_1 on the periodic orbit, in foot 1's heading frame
      const Vec2 offset(0.5 * T * v_cmd.x() * coth_m1,
                        0.5 * T * v_cmd.y() * coth_m1 - side * 0.5 * w * one_m_tanh);
      centre = xi_1_ - rotate(yaw, offset) - side * 0.5 * w * lateralAxis(yaw);
    } else {
      centre += T * rotate(yaw_prev + 0.5 * yaw_rate * T, v_cmd);
    }
    plan_.nominal_world.row(k - 1) = (centre + side * 0.5 * w * lateralAxis(yaw)).transpose();
    plan_.footstep_yaw[k - 1] = yaw;
    plan_.footstep_side[k - 1] = side;
    v_ref_.row(k - 1) = rotate(yaw, v_cmd).transpose();
  }
}

// Reachability rows in the DCM decisions: p_k − p_{k−1} in foot k−1's frame.
// Needs xi_1_ (the DCM at the end of the current step) for the constants.
void LipmMpc::buildConstraints(const LipmMpcInput& in) {
  const int N = config_.horizon_steps;
  const double E = growth_;
  Qp& q = *qp_;
  q.C.setZero();
  for (int k = 1; k <= N; ++k) {
    const double yaw_prev = k == 1 ? in.stance_yaw : plan_.footstep_yaw[k - 2];
    const double cy = std::cos(yaw_prev), sy = std::sin(yaw_prev);
    const int side = plan_.footstep_side[k - 1];
    const int r_fwd = 2 * (k - 1), r_lat = r_fwd + 1;
    // weights of the world (x, y) displacement in each row
    const double wf[2] = {cy, sy}, wl[2] = {-side * sy, side * cy};
    double const_fwd = 0.0, const_lat = 0.0;  // the rows' constant part (moved to the bounds)
    for (int a = 0; a < 2; ++a) {
      const int off = a * N;
      // + p_k: d_k (−1/(E−1)) and d_{k−1} (E/(E−1)) or, for k = 1, the constant E ξ_1/(E−1)
      q.C(r_fwd, off + k - 1) += wf[a] * (-1.0 / (E - 1.0));
      q.C(r_lat, off + k - 1) += wl[a] * (-1.0 / (E - 1.0));
      if (k == 1) {
        const double p_const = E / (E - 1.0) * xi_1_[a];
        const_fwd += wf[a] * (p_const - in.p_stance_world[a]);  // − p_0
        const_lat += wl[a] * (p_const - in.p_stance_world[a]);
      } else {
        q.C(r_fwd, off + k - 2) += wf[a] * (E / (E - 1.0));
        q.C(r_lat, off + k - 2) += wl[a] * (E / (E - 1.0));
        // − p_{k−1}
        q.C(r_fwd, off + k - 2) -= wf[a] * (-1.0 / (E - 1.0));
        q.C(r_lat, off + k - 2) -= wl[a] * (-1.0 / (E - 1.0));
        if (k == 2) {
          const double p_const = E / (E - 1.0) * xi_1_[a];
          const_fwd -= wf[a] * p_const;
          const_lat -= wl[a] * p_const;
        } else {
          q.C(r_fwd, off + k - 3) -= wf[a] * (E / (E - 1.0));
          q.C(r_lat, off + k - 3) -= wl[a] * (E / (E - 1.0));
        }
      }
    }
    const double L = k == 1 ? config_.max_step_length : config_.planned_step_fraction * config_.max_step_length;
    q.lo[r_fwd] = -L - const_fwd;
    q.hi[r_fwd] = L - const_fwd;
    q.lo[r_lat] = config_.min_step_width - const_lat;
    q.hi[r_lat] = config_.max_step_width - const_lat;
  }
}

// The fallback: the nominal footsteps, each step projected onto the reachable set.
void LipmMpc::projectNominal(const LipmMpcInput& in) {
  const int N = config_.horizon_steps;
  Vec2 prev = in.p_stance_world;
  for (int k = 1; k <= N; ++k) {
    const double yaw_prev = k == 1 ? in.stance_yaw : plan_.footstep_yaw[k - 2];
    const int side = plan_.footstep_side[k - 1];
    const Vec2 delta_local = rotate(-yaw_prev, plan_.nominal_world.row(k - 1).transpose() - prev);
    const double L = k == 1 ? config_.max_step_length : config_.planned_step_fraction * config_.max_step_length;
    const double fwd = std::clamp(delta_local.x(), -L, L);
    const double lat = side * std::clamp(side * delta_local.y(), config_.min_step_width, config_.max_step_width);
    prev += rotate(yaw_prev, Vec2(fwd, lat));
    plan_.footsteps_world.row(k - 1) = prev.transpose();
  }
}

// CoM at the boundaries, from ξ and ζ (ξ_{k+1} = d_k when solved: no forward
// propagation of the unstable component; the fallback propagates it).
void LipmMpc::predictCom(bool from_solution) {
  const int N = config_.horizon_steps;
  const double E = growth_, decay = 1.0 / E;
  Vec2 xi = xi_1_, zeta = zeta_1_;
  for (int k = 0; k <= N; ++k) {
    if (k > 0) {
      const Vec2 p = plan_.footsteps_world.row(k - 1).transpose();
      for (int a = 0; a < 2; ++a)
        xi[a] = from_solution ? qp_->qp.results.x[a * N + k - 1] : p[a] + E * (xi[a] - p[a]);
      zeta = p + decay * (zeta - p);
    }
    plan_.com_position_world.row(k) = (0.5 * (xi + zeta)).transpose();
    plan_.com_velocity_world.row(k) = (0.5 * omega_ * (xi - zeta)).transpose();
  }
}

// After a step the decisions move up by one: d_k ← d_{k+1}, the last one
// extrapolated; the multipliers (2 rows per step) likewise.
void LipmMpc::shiftWarmStart() {
  const int N = config_.horizon_steps;
  auto& x = qp_->qp.results.x;
  auto& z = qp_->qp.results.z;
  for (int a = 0; a < 2; ++a) {
    const int off = a * N;
    for (int k = 0; k + 1 < N; ++k) x[off + k] = x[off + k + 1];
    if (N >= 3) x[off + N - 1] = 2.0 * x[off + N - 2] - x[off + N - 3];
  }
  for (int r = 0; r + 2 < 2 * N; ++r) z[r] = z[r + 2];
  z[2 * N - 2] = z[2 * N - 1] = 0.0;
}

LipmMpcStatus LipmMpc::solve(const LipmMpcInput& in) {
  const bool finite = in.c_com_world.allFinite() && in.v_com_world.allFinite() && in.p_stance_world.allFinite() &&
                      std::isfinite(in.stance_yaw) && std::isfinite(in.time_remaining) &&
                      in.v_cmd_heading.allFinite() && std::isfinite(in.yaw_rate_cmd) &&
                      (in.stance_side == FootSide::kLeft || in.stance_side == FootSide::kRight);
  if (!finite) {
    plan_.status = LipmMpcStatus::kInvalidInput;  // the previous plan stays
    return plan_.status;
  }
  const int N = config_.horizon_steps;
  const double tau = std::clamp(in.time_remaining, 0.0, config_.step_duration);

  // The QP is posed about the stance foot (origin o = p_0): its data stay O(1)
  // wherever the robot has walked to (in world coordinates, 10 m away, the
  // gradient's magnitude cost ProxQP its tolerances).
  const Vec2 origin = in.p_stance_world;
  LipmMpcInput rel = in;
  rel.c_com_world -= origin;
  rel.p_stance_world.setZero();

  // the state at the end of the current step, and its DCM / convergent parts
  for (int a = 0; a < 2; ++a) {
    const Vec2 x1 = lipmInStep(omega_, Vec2(rel.c_com_world[a], rel.v_com_world[a]), 0.0, tau);
    xi_1_[a] = x1[0] + x1[1] / omega_;
    zeta_1_[a] = x1[0] - x1[1] / omega_;
  }
  buildNominal(rel);
  buildConstraints(rel);

  // gradient per axis: Q G_vᵀ (F_v s_1 − v_ref) + R Mᵀ (F_p s_1 − p_ref)
  Qp& q = *qp_;
  for (int a = 0; a < 2; ++a) {
    const Vec2 s1(xi_1_[a], zeta_1_[a]);
    residual_.noalias() = F_v_ * s1;
    residual_ -= v_ref_.col(a);
    q.g.segment(a * N, N).noalias() = config_.q_velocity * G_v_.transpose() * residual_;
    residual_.noalias() = F_p_ * s1;
    residual_ -= plan_.nominal_world.col(a);
    q.g.segment(a * N, N).noalias() += config_.r_zmp * M_.transpose() * residual_;
  }

  if (has_previous_ && config_.warm_start) {
    if (in.stance_side != previous_side_) shiftWarmStart();
    for (int a = 0; a < 2; ++a)  // the previous solution, moved to this origin
      q.qp.results.x.segment(a * N, N).array() -= origin[a] - previous_origin_[a];
  }
  has_previous_ = true;
  previous_side_ = in.stance_side;
  previous_origin_ = origin;

  bool ok = q.g.allFinite() && q.lo.allFinite() && q.hi.allFinite() && q.C.allFinite();
  if (ok) {
    // g, l, u straight into the model: update() would copy them through an
    // Eigen temporary (a heap allocation each); C through update() (no
    // temporary) so that ProxQP refactorizes.
    q.qp.model.g = q.g;
    q.qp.model.l = q.lo;
    q.qp.model.u = q.hi;
    q.qp.update(proxsuite::nullopt, proxsuite::nullopt, proxsuite::nullopt, proxsuite::nullopt, q.C,
                proxsuite::nullopt, proxsuite::nullopt, false);
    q.qp.solve();
    ok = q.qp.results.info.status == proxsuite::proxqp::QPSolverOutput::PROXQP_SOLVED && q.qp.results.x.allFinite();
  }
  plan_.qp_iterations = static_cast<int>(q.qp.results.info.iter);
  plan_.qp_status = static_cast<int>(q.qp.results.info.status);
  plan_.time_remaining = tau;
  plan_.c_com_world = in.c_com_world;
  plan_.v_com_world = in.v_com_world;
  plan_.p_stance_world = in.p_stance_world;
  plan_.stance_side = in.stance_side;
  if (ok) {
    const double E = growth_;
    const auto& d = q.qp.results.x;
    for (int a = 0; a < 2; ++a)
      for (int k = 0; k < N; ++k)
        plan_.footsteps_world(k, a) = ((k == 0 ? E * xi_1_[a] : E * d[a * N + k - 1]) - d[a * N + k]) / (E - 1.0);
    predictCom(true);
    plan_.status = LipmMpcStatus::kSolved;
  } else {
    projectNominal(rel);
    predictCom(false);
    plan_.status = LipmMpcStatus::kNotConverged;
    q.qp.results.x.setZero();  // no warm start from a bad iterate
    q.qp.results.z.setZero();
  }
  // back to world coordinates
  plan_.footsteps_world.rowwise() += origin.transpose();
  plan_.nominal_world.rowwise() += origin.transpose();
  plan_.com_position_world.rowwise() += origin.transpose();
  return plan_.status;
}

}  // namespace poise
