#pragma once
// The jerk-level whole-body solve ("Global Motion Control and Support Base Planning", §III-B–D): one tick's
// whole-body problem — a quadratic task cost in n reduced variables z with m linear plant limits l ≤ C z ≤ u —
// solved not as a QP but as the paper's analytic, non-prioritised solution.
//
// The unknown is the increment over the previous tick's solution, δ = z − z_prev (the joint jerks times the
// period, eq. 8). The task cost ½ zᵀH z + gᵀz is exactly quadratic in δ (the dynamics are linear in δ over one
// step, §III-C), and every plant limit is a control potential of V_G's kind (§III-D), an exterior penalty
//   ρᵢ · max(0, cᵢᵀz − uᵢ, lᵢ − cᵢᵀz)²,    ρᵢ = limit_weight · s / rᵢ²,    s = the mean of H's diagonal,
// quadratic in δ on each side of its bound; rᵢ is the caller's unit for row i (e.g. the norm of the row before
// any change of variables, so that equal limits on two feet weigh the same whichever foot's wrench is
// eliminated), and s makes limit_weight relative to the tasks' curvature. (The rows' compliances under the
// tasks, cᵢᵀH⁻¹cᵢ, are no scale: limits that bind together, as both soles' CoP rows under a CoM acceleration,
// are each compliant alone through the free internal wrench and stiff together.)
// The jerk cost ε Σₖ Hₖₖ δₖ² (smoothing ε, per unknown relative to its own curvature) keeps L positive definite
// and leaves weakly weighted unknowns (a contact wrench) as free as the tasks leave them.
// A pass solves K = L δ (eqs. 10, 11) with the rows violated at the last iterate. Starting from z_prev (the
// paper's control flow: the accelerations of t_{n−1}), the passes are Newton's method on that convex piecewise
// quadratic cost, each step halved until the cost does not rise, exact once the set of violated rows repeats
// after a full step. A limit holds only to within its penalty, so the caller still clips what must hold.
//
// Fixed n, m; everything is allocated in the constructor: solve() allocates nothing and never throws.
#include "poise/common/fields.hpp"
#include "poise/common/types.hpp"
#include "poise/control/gmc/jerk_solution.hpp"

#include <vector>

namespace poise::gmc {

struct JerkLevelConfig {
  double limit_weight{1e4};  ///< ρ relative to the tasks' mean curvature (above); > 0
  int max_passes{4};         ///< Newton passes per tick (each one n × n LDLT); ≥ 1
  double smoothing{1e-8};    ///< ε of the jerk cost ε Σₖ Hₖₖ δₖ²; in [0, 1]

  template <class V>
  static void fields(V& v) {
    using C = JerkLevelConfig;
    v("limit_weight", &C::limit_weight, field::above(0.0, "> 0"), "",
      "the plant limits' penalty weight, relative to the tasks' mean curvature and per unit row");
    v("max_passes", &C::max_passes, field::in(1.0, 1000.0, "in [1, 1000]"), "",
      "Newton passes per tick on the penalised cost (each one linear solve)");
    v("smoothing", &C::smoothing, field::in(0.0, 1.0), "",
      "weight of the jerk cost Σ H_kk (z_k − z_prev,k)², relative to each unknown's own curvature");
  }
  /// Throws std::invalid_argument naming the field, its value and the valid range.
  void validate() const;
};

class JerkLevelSolver {
 public:
  /// unknowns n ≥ 1, limit rows m ≥ 0. Throws std::invalid_argument on a bad size or config.
  JerkLevelSolver(int unknowns, int limit_rows, const JerkLevelConfig& config = {});

  /// One tick: H (n × n, symmetric positive definite), g (n), C (m × n), l, u (m; beyond ±1e19 unbounded),
  /// z_prev (n), row_scale (m; rᵢ above, ≤ 0 ignores the row). False (solution() unchanged) on a wrong size, a
  /// non-finite input or a failed factorization. RT-safe.
  bool solve(const Eigen::Ref<const RowMatX>& H, const Eigen::Ref<const VecX>& g, const Eigen::Ref<const RowMatX>& C,
             const Eigen::Ref<const VecX>& l, const Eigen::Ref<const VecX>& u, const Eigen::Ref<const VecX>& z_prev,
             const Eigen::Ref<const VecX>& row_scale);

  const JerkLevelConfig& config() const { return config_; }
  const VecX& solution() const { return z_; }  ///< z
  int passes() const { return passes_; }       ///< of the last solve
  /// Rows outside their bounds at the solution (the penalties acting), and the largest excess, in the row's
  /// own units.
  int violatedRows() const { return violated_; }
  double maxViolation() const { return max_violation_; }

 private:
  /// Marks the rows violated at z (active_), counts them; true if the set differs from the previous one.
  bool markViolated(const Eigen::Ref<const RowMatX>& C, const Eigen::Ref<const VecX>& l,
                    const Eigen::Ref<const VecX>& u, const VecX& z);

  /// Row i's excess over its bound at z (0 inside) and the side it is on (−1 below l, +1 above u, 0 inside).
  static double excess(const Eigen::Ref<const RowMatX>& C, const Eigen::Ref<const VecX>& l,
                       const Eigen::Ref<const VecX>& u, int i, const VecX& z, signed char& side);
  /// ρᵢ of this tick.
  double penalty(const Eigen::Ref<const VecX>& row_scale, int i) const;
  /// The penalised cost at z.
  double cost(const Eigen::Ref<const RowMatX>& H, const Eigen::Ref<const VecX>& g, const Eigen::Ref<const RowMatX>& C,
              const Eigen::Ref<const VecX>& l, const Eigen::Ref<const VecX>& u, const Eigen::Ref<const VecX>& z_prev,
              const Eigen::Ref<const VecX>& row_scale, const VecX& z);

  JerkLevelConfig config_;
  int n_, m_;
  JerkSolution solution_;
  VecX z_, z_cur_, z_try_, step_, tmp_, grad_;
  double scale_{1.0};  // s of this tick
  std::vector<signed char> active_;  // per row: −1 below l, +1 above u, 0 inside
  int passes_{0}, violated_{0};
  double max_violation_{0.0};
};

}  // namespace poise::gmc
