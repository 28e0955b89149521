#pragma once
// The analytic, non-prioritised jerk-level solution ("Global Motion Control and Support Base Planning", §III-C,
// eqs. 9–11). With the dynamics linear in the joint jerks δα̈ over one control step, every cost term is a
// weighted squared residual of a row,
//   V = Σⱼ wⱼ (kⱼ − Σᵢ lⱼᵢ δα̈ᵢ)²,                                                          (eq. 9, weighted)
// and its minimum solves one linear system, K = L δα̈ with K_m = Σⱼ wⱼ kⱼ lⱼₘ, L_mn = Σⱼ wⱼ lⱼₘ lⱼₙ (eqs. 10, 11).
// The paper's rows are unweighted; a weight wⱼ ≥ 0 per row is the same as scaling the row by √wⱼ.
//
// Rank deficiency (fewer independent rows than unknowns, e.g. a task that leaves joints free) makes L singular.
// A Tikhonov term ε·s·I is added, s the mean of L's diagonal (so ε is scale-free): the solution is then the
// least-squares one of the rows with, among those, the least norm, up to a relative error of order ε s / σ²
// (σ² the least non-zero eigenvalue of L) plus the rounding of the normal equations, of order 1e-16 / ε. The
// default ε = 1e-8 balances the two.
//
// Rows are accumulated into K and L as they are added (O(n²) storage, no row count limit). Fixed n;
// everything is allocated in the constructor: add / solve allocate nothing.
#include "poise/common/types.hpp"

#include <Eigen/Cholesky>

namespace poise::gmc {

class JerkSolution {
 public:
  /// unknowns: n ≥ 1 (the joints' jerks); regularization: ε ≥ 0 (relative Tikhonov weight, above).
  /// Throws std::invalid_argument on a bad size or ε.
  explicit JerkSolution(int unknowns, double regularization = 1e-8);

  /// Starts a new tick: K = 0, L = 0. RT-safe.
  void clear();
  /// Adds the term w (k − lᵀ δα̈)²; l has n entries (any stride: a matrix row binds without a copy).
  /// False (nothing added) for a wrong size, w < 0 or a non-finite input. RT-safe.
  bool addRow(double weight, double k, const Eigen::Ref<const VecX, 0, Eigen::InnerStride<>>& l);
  /// Adds the quadratic ½ δα̈ᵀ P δα̈ + qᵀ δα̈ (P n × n symmetric, its lower triangle read; q n): the same as
  /// rows with Σⱼ 2 wⱼ lⱼ lⱼᵀ = P and Σⱼ −2 wⱼ kⱼ lⱼ = q, so L += ½ P, K −= ½ q. Counts as one row. False (nothing
  /// added) for a wrong size or a non-finite input. RT-safe.
  bool addQuadratic(const Eigen::Ref<const RowMatX>& P, const Eigen::Ref<const VecX>& q);
  /// Adds the term d δα̈ₖ² (L_kk += d), d ≥ 0. False (nothing added) for a bad index or d. RT-safe.
  bool addDiagonal(int k, double d);
  /// Solves (L + ε s I) δα̈ = K. False (the previous solution kept) when there is no row or the solve fails.
  /// RT-safe.
  bool solve();

  int unknowns() const { return static_cast<int>(k_.size()); }
  int rows() const { return rows_; }
  const VecX& solution() const { return x_; }   ///< δα̈
  const VecX& normalVector() const { return k_; }  ///< K
  /// L (its lower triangle; the upper one is not filled).
  const MatX& normalMatrix() const { return l_; }

 private:
  double regularization_;
  int rows_{0};
  VecX k_;
  MatX l_;
  MatX l_reg_;
  VecX x_;
  Eigen::LDLT<MatX> ldlt_;
};

}  // namespace poise::gmc
