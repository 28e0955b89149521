#include "poise/control/gmc/jerk_solution.hpp"

#include <cmath>

#include "poise/common/config_error.hpp"

namespace poise::gmc {

JerkSolution::JerkSolution(int unknowns, double regularization)
    : regularization_(regularization),
      k_(VecX::Zero(unknowns > 0 ? unknowns : 1)),
      l_(MatX::Zero(k_.size(), k_.size())),
      l_reg_(MatX::Zero(k_.size(), k_.size())),
      x_(VecX::Zero(k_.size())),
      ldlt_(k_.size()) {
  requireConfig(unknowns >= 1, "JerkSolution", "unknowns", unknowns, ">= 1");
  requireConfig(regularization >= 0.0 && regularization <= 1.0, "JerkSolution", "regularization", regularization,
                "in [0, 1]");
}

void JerkSolution::clear() {
  k_.setZero();
  l_.setZero();
  rows_ = 0;
}

bool JerkSolution::addRow(double weight, double k, const Eigen::Ref<const VecX, 0, Eigen::InnerStride<>>& l) {
  const Eigen::Index n = k_.size();
  if (l.size() != n || !(weight >= 0.0) || !std::isfinite(weight) || !std::isfinite(k) || !l.allFinite())
    return false;
  // K += w k l;  L += w l lᵀ (lower triangle).
  for (Eigen::Index j = 0; j < n; ++j) {
    const double wl = weight * l[j];
    k_[j] += wl * k;
    for (Eigen::Index i = j; i < n; ++i) l_(i, j) += wl * l[i];
  }
  ++rows_;
  return true;
}

bool JerkSolution::addQuadratic(const Eigen::Ref<const RowMatX>& P, const Eigen::Ref<const VecX>& q) {
  const Eigen::Index n = k_.size();
  if (P.rows() != n || P.cols() != n || q.size() != n || !P.allFinite() || !q.allFinite()) return false;
  l_.triangularView<Eigen::Lower>() += 0.5 * P;
  k_ -= 0.5 * q;
  ++rows_;
  return true;
}

bool JerkSolution::addDiagonal(int k, double d) {
  if (k < 0 || k >= k_.size() || !(d >= 0.0) || !std::isfinite(d)) return false;
  l_(k, k) += d;
  return true;
}

bool JerkSolution::solve() {
  if (rows_ == 0) return false;
  const Eigen::Index n = k_.size();
  l_reg_ = l_;  // LDLT reads the lower triangle only
  double scale = l_.diagonal().sum() / static_cast<double>(n);
  if (!(scale > 0.0)) scale = 1.0;
  l_reg_.diagonal().array() += regularization_ * scale;
  ldlt_.compute(l_reg_);
  if (ldlt_.info() != Eigen::Success) return false;
  // Solve into x_ without a temporary: x := L⁻¹ K in place.
  x_ = k_;
  ldlt_.solveInPlace(x_);
  if (!x_.allFinite()) {
    x_.setZero();
    return false;
  }
  return true;
}

}  // namespace poise::gmc
