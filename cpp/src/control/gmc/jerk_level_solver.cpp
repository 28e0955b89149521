#include "poise/control/gmc/jerk_level_solver.hpp"

#include <algorithm>
#include <cmath>

#include "poise/common/config_error.hpp"

namespace poise::gmc {
namespace {
constexpr double kUnbounded = 1e19;  // |bound| beyond this: no limit
}

void JerkLevelConfig::validate() const { checkRanges("JerkLevelConfig", *this); }

JerkLevelSolver::JerkLevelSolver(int unknowns, int limit_rows, const JerkLevelConfig& config)
    : config_((config.validate(), config)),
      n_(unknowns),
      m_(limit_rows),
      solution_(unknowns >= 1 ? unknowns : 1, 0.0),  // the smoothing below keeps L positive definite
      z_(VecX::Zero(unknowns >= 1 ? unknowns : 1)),
      z_cur_(z_),
      z_try_(z_),
      step_(z_),
      tmp_(z_),
      grad_(z_),
      active_(static_cast<std::size_t>(std::max(limit_rows, 0)), 0) {
  requireConfig(unknowns >= 1, "JerkLevelSolver", "unknowns", unknowns, ">= 1");
  requireConfig(limit_rows >= 0, "JerkLevelSolver", "limit_rows", limit_rows, ">= 0");
}

double JerkLevelSolver::excess(const Eigen::Ref<const RowMatX>& C, const Eigen::Ref<const VecX>& l,
                               const Eigen::Ref<const VecX>& u, int i, const VecX& z, signed char& side) {
  const double cz = C.row(i).dot(z);
  side = 0;
  if (u[i] < kUnbounded && cz > u[i]) {
    side = 1;
    return cz - u[i];
  }
  if (l[i] > -kUnbounded && cz < l[i]) {
    side = -1;
    return l[i] - cz;
  }
  return 0.0;
}

double JerkLevelSolver::penalty(const Eigen::Ref<const VecX>& row_scale, int i) const {
  const double r = row_scale[i];
  return r > 0.0 && std::isfinite(r) ? config_.limit_weight * scale_ / (r * r) : 0.0;
}

double JerkLevelSolver::cost(const Eigen::Ref<const RowMatX>& H, const Eigen::Ref<const VecX>& g,
                             const Eigen::Ref<const RowMatX>& C, const Eigen::Ref<const VecX>& l,
                             const Eigen::Ref<const VecX>& u, const Eigen::Ref<const VecX>& z_prev,
                             const Eigen::Ref<const VecX>& row_scale, const VecX& z) {
  tmp_.noalias() = H * z;
  double v = 0.5 * z.dot(tmp_) + g.dot(z);
  for (int k = 0; k < n_; ++k) v += config_.smoothing * H(k, k) * (z[k] - z_prev[k]) * (z[k] - z_prev[k]);
  for (int i = 0; i < m_; ++i) {
    signed char side;
    const double e = excess(C, l, u, i, z, side);
    if (side != 0) v += penalty(row_scale, i) * e * e;
  }
  return v;
}

bool JerkLevelSolver::markViolated(const Eigen::Ref<const RowMatX>& C, const Eigen::Ref<const VecX>& l,
                                   const Eigen::Ref<const VecX>& u, const VecX& z) {
  bool changed = false;
  violated_ = 0;
  max_violation_ = 0.0;
  for (int i = 0; i < m_; ++i) {
    signed char side;
    const double e = excess(C, l, u, i, z, side);
    if (side != 0) ++violated_;
    max_violation_ = std::max(max_violation_, e);
    const auto k = static_cast<std::size_t>(i);
    changed = changed || side != active_[k];
    active_[k] = side;
  }
  return changed;
}

bool JerkLevelSolver::solve(const Eigen::Ref<const RowMatX>& H, const Eigen::Ref<const VecX>& g,
                            const Eigen::Ref<const RowMatX>& C, const Eigen::Ref<const VecX>& l,
                            const Eigen::Ref<const VecX>& u, const Eigen::Ref<const VecX>& z_prev,
                            const Eigen::Ref<const VecX>& row_scale) {
  passes_ = 0;
  if (H.rows() != n_ || H.cols() != n_ || g.size() != n_ || C.rows() != m_ || C.cols() != n_ || l.size() != m_ ||
      u.size() != m_ || z_prev.size() != n_ || row_scale.size() != m_)
    return false;
  if (!(H.allFinite() && g.allFinite() && C.allFinite() && z_prev.allFinite())) return false;
  for (int i = 0; i < m_; ++i)
    if (std::isnan(l[i]) || std::isnan(u[i])) return false;
  scale_ = H.diagonal().sum() / static_cast<double>(n_);
  if (!(scale_ > 0.0) || !std::isfinite(scale_)) scale_ = 1.0;
  // The task cost in δ = z − z_prev: ½ δᵀ H δ + (H z_prev + g)ᵀ δ (+ const).
  grad_.noalias() = H * z_prev;
  grad_ += g;
  z_cur_ = z_prev;
  markViolated(C, l, u, z_cur_);
  double v_cur = cost(H, g, C, l, u, z_prev, row_scale, z_cur_);
  for (int pass = 0; pass < config_.max_passes; ++pass) {
    solution_.clear();
    solution_.addQuadratic(H, grad_);
    // the jerk cost ε Σₖ Hₖₖ δₖ² (per unknown, relative to its own curvature)
    for (int k = 0; k < n_; ++k) solution_.addDiagonal(k, config_.smoothing * H(k, k));
    // Each row violated at the iterate: ρᵢ (bᵢ − cᵢᵀ z_prev − cᵢᵀ δ)², bᵢ its bound on the violated side.
    for (int i = 0; i < m_; ++i) {
      const signed char side = active_[static_cast<std::size_t>(i)];
      if (side == 0) continue;
      const double rho = penalty(row_scale, i);
      if (!(rho > 0.0)) continue;
      const double bound = side > 0 ? u[i] : l[i];
      solution_.addRow(rho, bound - C.row(i).dot(z_prev), C.row(i).transpose());
    }
    if (!solution_.solve()) return false;
    ++passes_;
    // The step to the minimum of this set's quadratic, halved until the true (piecewise quadratic) cost does
    // not rise: where the set of violated rows changes along the step, a full step can overshoot and cycle.
    step_ = z_prev + solution_.solution() - z_cur_;
    double t = 1.0, v_try = v_cur;
    bool descended = false;
    for (int halving = 0; halving < 30; ++halving) {
      z_try_ = z_cur_ + t * step_;
      v_try = cost(H, g, C, l, u, z_prev, row_scale, z_try_);
      if (v_try <= v_cur) {
        descended = true;
        break;
      }
      t *= 0.5;
    }
    if (!descended) break;  // no descent left: z_cur_ is the minimum to rounding
    const bool full_step = t == 1.0;
    z_cur_ = z_try_;
    v_cur = v_try;
    if (!markViolated(C, l, u, z_cur_) && full_step) break;  // the same rows after a full step: exact
  }
  markViolated(C, l, u, z_cur_);
  if (!z_cur_.allFinite()) return false;
  z_ = z_cur_;
  return true;
}

}  // namespace poise::gmc
