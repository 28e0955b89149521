#include "poise/control/gmc/gmc_potential.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

#include "poise/common/config_error.hpp"

namespace poise::gmc {

void GmcPotentialConfig::validate() const { checkRanges("GmcPotentialConfig", *this); }

const char* toString(GmcSolveStatus s) {
  switch (s) {
    case GmcSolveStatus::kConverged: return "converged";
    case GmcSolveStatus::kMaxIterations: return "iteration cap reached";
    case GmcSolveStatus::kNoSupportBase: return "no support base (V_SB off)";
    case GmcSolveStatus::kNoGroundReaction: return "no ground reaction at the start";
    case GmcSolveStatus::kNonFinite: return "non-finite input";
  }
  return "?";
}

GmcPotential::GmcPotential(const GmcPotentialConfig& config, const GlobalBody& body, double cm_height)
    : config_((config.validate(), config)), body_(body) {
  requireConfig(body.mass > 0.0, "GmcPotential", "mass", body.mass, "> 0 kg");
  requireConfig(body.gravity > 0.0, "GmcPotential", "gravity", body.gravity, "> 0 m/s^2");
  requireConfig(cm_height > 0.0, "GmcPotential", "cm_height", cm_height, "> 0 m");
  const double weight = body.mass * body.gravity, moment = weight * cm_height;
  w_gs_ << config.torque_weight_x / (moment * moment), config.torque_weight_y / (moment * moment),
      config.torque_weight_z / (moment * moment), config.force_weight_x / (weight * weight),
      config.force_weight_y / (weight * weight), config.force_weight_z / (weight * weight);
}

void GmcPotential::setState(const Vec3& r_cm, double ground_z) {
  r_cm_ = r_cm;
  ground_z_ = ground_z;
}

void GmcPotential::setDesired(const Vec6& f_des) { f_des_ = f_des; }

void GmcPotential::setSupportBase(const SupportBase& base) {
  has_support_ = base.valid() && base.radius(1) > 0.0;
  if (!has_support_) {
    innermost_.setZero();
    metric_.setZero();
    margin_ = 0.0;
    return;
  }
  base_ = base;
  margin_ = config_.edge_margin * base.radius(1);
  innermost_ = base.innermost();
  metric_.setZero();
  for (int i = 0; i < 2; ++i) metric_ += base.axis(i) * base.axis(i).transpose() / (base.radius(i) * base.radius(i));
}

void GmcPotential::setGrand(const Vec6& f_grand, const Mat6& w_grand) {
  f_grand_ = f_grand;
  w_grand_ = 0.5 * (w_grand + w_grand.transpose());
}

double GmcPotential::globalState(const Vec6& f) const {
  const Vec6 e = f - f_des_;
  return e.dot(w_gs_.cwiseProduct(e));
}
Vec6 GmcPotential::globalStateGradient(const Vec6& f) const { return 2.0 * w_gs_.cwiseProduct(f - f_des_); }

double GmcPotential::grand(const Vec6& f) const {
  const Vec6 e = f - f_grand_;
  return e.dot(w_grand_ * e);
}
Vec6 GmcPotential::grandGradient(const Vec6& f) const { return 2.0 * (w_grand_ * (f - f_grand_)); }

double GmcPotential::edgeShortfall(const Vec2& zmp, Vec2& nu) const {
  const double d = base_.signedDistance(zmp, nu);
  return d < margin_ ? (margin_ - d) / margin_ : 0.0;
}

double GmcPotential::supportBase(const Vec6& f) const {
  if (!supportActive()) return 0.0;
  const ForcingZmp z = zmp(f);
  if (!z.valid) return std::numeric_limits<double>::infinity();
  const Vec2 e = z.zmp - innermost_;
  Vec2 nu;
  const double g = edgeShortfall(z.zmp, nu);
  return config_.support_weight * e.dot(metric_ * e) + config_.edge_weight * g * g;
}

Vec6 GmcPotential::supportBaseGradient(const Vec6& f) const {
  if (!supportActive()) return Vec6::Zero();
  const ForcingZmp z = zmp(f);
  if (!z.valid) return Vec6::Zero();
  Vec2 nu;
  const double g = edgeShortfall(z.zmp, nu);
  const Vec2 dv_dzmp = 2.0 * config_.support_weight * (metric_ * (z.zmp - innermost_)) -
                       (2.0 * config_.edge_weight * g / margin_) * nu;
  return z.jacobian.transpose() * dv_dzmp;
}

GmcSolution GmcPotential::minimize() const {
  GmcSolution out;
  if (!r_cm_.allFinite() || !std::isfinite(ground_z_) || !f_des_.allFinite() || !f_grand_.allFinite() ||
      !w_grand_.allFinite()) {
    out.status = GmcSolveStatus::kNonFinite;
    out.forcing = f_des_.allFinite() ? f_des_ : Vec6::Zero();
    out.zmp = zmp(out.forcing);
    return out;
  }
  const Mat6 w_gs = w_gs_.asDiagonal();
  const Mat6 w_quadratic = w_gs + w_grand_;
  // The start: argmin V_GS + V_G = f_des + (W_GS + W_G)⁻¹ W_G (f_G − f_des) (exactly f_des when W_G = 0).
  Vec6 f = f_des_;
  if (!w_grand_.isZero(0.0)) {
    const Eigen::LDLT<Mat6> ldlt(w_quadratic);
    const Vec6 shift = ldlt.solve(w_grand_ * (f_grand_ - f_des_));
    if (ldlt.info() == Eigen::Success && shift.allFinite()) f += shift;
  }
  if (!supportActive()) {
    out.status = has_support_ ? GmcSolveStatus::kConverged : GmcSolveStatus::kNoSupportBase;
    out.forcing = f;
    out.zmp = zmp(f);
    out.value = total(f);
    return out;
  }
  ForcingZmp z = zmp(f);
  if (!z.valid) {
    out.status = GmcSolveStatus::kNoGroundReaction;
    out.forcing = f;
    out.zmp = z;
    out.value = globalState(f) + grand(f);
    return out;
  }
  double value = total(f);
  out.status = GmcSolveStatus::kMaxIterations;
  const double w_sb = config_.support_weight;
  int it = 0;
  while (it < config_.max_iterations) {
    ++it;
    // Newton with the exact Hessian where it is positive definite, else Gauss–Newton (the ZMP linearised at f,
    // its F_z column included). With p = ½ ∂V_SB/∂r_zmp and u = Jᵀ p (½ ∂V_SB/∂f), ½∇²V_SB = w_SB Jᵀ S J
    // + w_edge/m² Jᵀ ν νᵀ J (where the bound acts) + C, C = −(u e_zᵀ + e_z uᵀ) / D from
    // ∂²r_zmp,k/∂f² = −(J_kᵀ e_zᵀ + e_z J_k) / D (e_z the F_z direction); the boundary's own curvature (at the
    // hull's corners, outside) is left out.
    const Vec2 e = z.zmp - innermost_;
    Vec2 nu;
    const double g = edgeShortfall(z.zmp, nu);
    const Vec2 p = w_sb * (metric_ * e) - (config_.edge_weight * g / margin_) * nu;
    const Vec6 u = z.jacobian.transpose() * p;
    const Vec6 half_gradient = w_gs_.cwiseProduct(f - f_des_) + w_grand_ * (f - f_grand_) + u;
    Mat6 gauss_newton = w_quadratic + w_sb * (z.jacobian.transpose() * metric_ * z.jacobian);
    if (g > 0.0) {
      const Vec6 jn = z.jacobian.transpose() * nu;
      gauss_newton.noalias() += (config_.edge_weight / (margin_ * margin_)) * jn * jn.transpose();
    }
    Mat6 newton = gauss_newton;
    newton.col(kForce + 2) -= u / z.load;
    newton.row(kForce + 2) -= u.transpose() / z.load;
    Eigen::LDLT<Mat6> ldlt(newton);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0.0).all()) ldlt.compute(gauss_newton);
    const Vec6 step = -ldlt.solve(half_gradient);
    if (ldlt.info() != Eigen::Success || !step.allFinite()) break;
    // Halve the step until V_GMC does not increase (up to rounding at the minimum).
    double alpha = 1.0;
    bool accepted = false;
    Vec6 f_new;
    double value_new = value;
    for (int k = 0; k < 30; ++k, alpha *= 0.5) {
      f_new = f + alpha * step;
      value_new = total(f_new);
      if (std::isfinite(value_new) && value_new <= value + 1e-14 * (1.0 + std::abs(value))) {
        accepted = true;
        break;
      }
    }
    const double step_norm = alpha * std::sqrt(step.dot(w_gs_.cwiseProduct(step)));
    if (!accepted) {
      // No descent along a direction of a positive-definite model: f is a minimum to rounding.
      out.status = GmcSolveStatus::kConverged;
      break;
    }
    f = f_new;
    value = value_new;
    z = zmp(f);
    if (step_norm <= config_.tolerance) {
      out.status = GmcSolveStatus::kConverged;
      break;
    }
  }
  out.forcing = f;
  out.zmp = z;
  out.value = value;
  out.iterations = it;
  return out;
}

}  // namespace poise::gmc
