// ProxQP's dense solver, included through this header by every poise source
// that uses it, so that its active-set updates allocate nothing.
//
// When constraints enter the active set, ProxQP inserts their rows into its
// LDLᵀ factor (proxsuite/linalg/dense/modify.hpp, ldlt_insert_rows_and_cols):
// l21 += −1 · l20 · (D₀ l10ᵀ). With one row below the inserted block and two
// or more inserted constraints, l21 is a single row, and Eigen 3.4 evaluates
// the product as a row-major GEMV whose vector is a row of the scaled matrix
// (−1 · l20).row(0). Eigen's BLAS traits know a scaled matrix and a block of a
// matrix, but not a block of a scaled matrix, so the GEMV copies that row into
// a heap temporary: a malloc on the real-time thread, rare (one in about
// twenty runs of rt_loop_test's 1000 walking ticks).
//
// The specialisation below teaches Eigen that a row of (α · X) is α times the
// same row of X: the GEMV then takes the factor out and reads the strided row
// through its stack buffer, as it does for any strided vector. Same values,
// no allocation (tests/cpp/control/proxqp_allocation_test.cpp). It must be
// seen before proxsuite's headers in every translation unit that includes
// them; only rows are specialised, the one shape the solver produces.
#pragma once

#include <Eigen/Core>

namespace Eigen {
namespace internal {

template <typename Scalar, typename Plain, typename Xpr, bool InnerPanel>
struct blas_traits<
    Block<const CwiseBinaryOp<scalar_product_op<Scalar>, const CwiseNullaryOp<scalar_constant_op<Scalar>, Plain>, Xpr>,
          1, Dynamic, InnerPanel>> : blas_traits<Block<Xpr, 1, Dynamic, InnerPanel>> {
  typedef Block<const CwiseBinaryOp<scalar_product_op<Scalar>, const CwiseNullaryOp<scalar_constant_op<Scalar>, Plain>, Xpr>,
                1, Dynamic, InnerPanel>
      XprType;
  typedef Block<Xpr, 1, Dynamic, InnerPanel> _ExtractType;
  typedef _ExtractType ExtractType;
  typedef ExtractType DirectLinearAccessType;  // strided: the GEMV packs it into its stack buffer
  enum { HasScalarFactor = true };
  static inline ExtractType extract(const XprType& x) {
    return ExtractType(x.nestedExpression().rhs(), x.startRow(), x.startCol(), x.rows(), x.cols());
  }
  static inline Scalar extractScalarFactor(const XprType& x) { return x.nestedExpression().lhs().functor().m_other; }
};

}  // namespace internal
}  // namespace Eigen

#include <proxsuite/proxqp/dense/dense.hpp>
