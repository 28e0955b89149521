// ProxQP's LDLᵀ active-set update allocates nothing through poise's include of
// it (poise/common/proxqp_dense.hpp): blocks of 1–3 constraints inserted at
// every position of a 30 × 30 factor, ten random matrices each, the shapes
// ProxQP's active-set changes produce. Among them the one that made Eigen's
// row-major GEMV copy a row of a scaled matrix into a heap temporary: two or
// more rows landing just above the factor's last row.
#define BOOST_TEST_MODULE proxqp_allocation
#include <boost/test/unit_test.hpp>

#include <vector>

#include "poise/common/proxqp_dense.hpp"
#include "support/allocation_counter.hpp"

#include <proxsuite/linalg/veg/util/dynstack_alloc.hpp>

using Ldlt = proxsuite::linalg::dense::Ldlt<double>;

BOOST_AUTO_TEST_CASE(inserting_constraints_into_the_factor_allocates_nothing_and_keeps_it_exact) {
  const int n = 30;
  int cases = 0, above_last_row = 0;
  for (int r = 1; r <= 3; ++r) {
    for (int i = 0; i <= n; ++i) {
      for (unsigned draw = 0; draw < 10; ++draw) {
        std::srand(1000u * static_cast<unsigned>(100 * r + i) + draw);
        const Eigen::MatrixXd M = Eigen::MatrixXd::Random(n + r, n + r);
        const Eigen::MatrixXd A = M * M.transpose() + (n + r) * Eigen::MatrixXd::Identity(n + r, n + r);
        std::vector<int> kept;  // A without the r rows and columns at i: the factor before the insert
        for (int j = 0; j < n + r; ++j)
          if (j < i || j >= i + r) kept.push_back(j);
        Eigen::MatrixXd A0(n, n);
        for (int a = 0; a < n; ++a)
          for (int b = 0; b < n; ++b) A0(a, b) = A(kept[a], kept[b]);
        const Eigen::MatrixXd block = A.middleCols(i, r);

        proxsuite::linalg::veg::Vec<unsigned char> buffer;
        buffer.resize_for_overwrite((Ldlt::factorize_req(n + r) | Ldlt::insert_block_at_req(n + r, r)).alloc_req());
        proxsuite::linalg::veg::dynstack::DynStackMut stack{proxsuite::linalg::veg::from_slice_mut, buffer.as_mut()};
        Ldlt ldl;
        ldl.reserve(n + r);  // ProxQP reserves its factor once, at init
        ldl.factorize(A0, stack);
        // where the block lands in the (diagonally pivoted) factor: one row below it is the shape that allocated
        const long landing = ldl.choose_insertion_position(i, block.col(0));
        if (r >= 2 && n - landing == 1) ++above_last_row;

        const long before = poise::test::heapAllocations();
        ldl.insert_block_at(i, block, stack);
        BOOST_TEST(poise::test::heapAllocations() == before, "r = " << r << ", i = " << i << ", draw " << draw);
        const double error = (ldl.dbg_reconstructed_matrix() - A).norm() / A.norm();
        BOOST_TEST(error < 1e-12, "r = " << r << ", i = " << i << ": relative error " << error);
        ++cases;
      }
    }
  }
  BOOST_TEST(cases == 3 * (n + 1) * 10);
  BOOST_TEST(above_last_row > 0);  // the formerly allocating shape was among them
}
