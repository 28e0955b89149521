// ParallelAnkle: IK/FK round trip, closure, Jacobian against finite
// differences, torque maps by virtual work, Newton iteration counts, status
// paths, geometry validation and zero heap allocation in the per-call methods.
#define BOOST_TEST_MODULE parallel_ankle
#include <boost/test/unit_test.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <ostream>
#include <stdexcept>
#include <string>

#include "poise/kinematics/parallel_ankle.hpp"

#include "support/allocation_counter.hpp"

using poise::test::heapAllocations;

namespace poise {
// Lets BOOST_TEST print statuses by name.
std::ostream& operator<<(std::ostream& os, AnkleStatus s) { return os << to_string(s); }
}  // namespace poise

using namespace poise;

namespace {

constexpr double kDeg = M_PI / 180.0;

// Test geometry: shank origin at the ankle (universal-joint) centre, both
// cranks pointing backward (e1 = −x) about +y, axes not coaxial; rod lengths
// chosen so that θ = 0 at q = 0.
AnkleGeometry testGeometry() {
  AnkleGeometry g;
  auto make = [](const Vec3& A, const Vec3& c) {
    AnkleChain ch;
    ch.axis_point_shank = A;
    ch.axis_dir_shank = Vec3::UnitY();
    ch.crank_zero_dir_shank = -Vec3::UnitX();
    ch.crank_radius = 0.05;
    ch.ball_point_foot = c;
    ch.rod_length = (A + ch.crank_radius * ch.crank_zero_dir_shank - c).norm();
    return ch;
  };
  g.chain_a = make(Vec3(0.0, 0.035, 0.30), Vec3(-0.05, 0.035, 0.0));
  g.chain_b = make(Vec3(0.02, -0.035, 0.25), Vec3(-0.05, -0.035, 0.0));
  return g;
}

// The 41 × 31 grid over roll ±40°, pitch −40°…+20°.
template <class F>
void forEachGridPoint(const AnkleGeometry& g, F&& f) {
  constexpr int kNr = 41, kNp = 31;
  for (int i = 0; i < kNr; ++i)
    for (int j = 0; j < kNp; ++j)
      f(Vec2(g.roll_min + (g.roll_max - g.roll_min) * i / (kNr - 1),
             g.pitch_min + (g.pitch_max - g.pitch_min) * j / (kNp - 1)));
}

bool isSolved(AnkleStatus s) { return s == AnkleStatus::kOk || s == AnkleStatus::kOutOfRange; }

template <class Ex>
auto messageHas(const std::string& needle) {
  return [needle](const Ex& e) {
    BOOST_TEST_MESSAGE("what(): " << e.what());
    return std::string(e.what()).find(needle) != std::string::npos;
  };
}

}  // namespace

BOOST_AUTO_TEST_CASE(geometry_helpers) {
  const ParallelAnkle ankle(testGeometry());
  const Vec2 q(0.3, -0.2);
  const Mat3 R = (Eigen::AngleAxisd(q[1], Vec3::UnitY()) * Eigen::AngleAxisd(q[0], Vec3::UnitX())).toRotationMatrix();
  BOOST_TEST((ParallelAnkle::footRotation(q) - R).norm() < 1e-15);
  BOOST_TEST((ankle.ballPoint(1, q) - R * testGeometry().chain_b.ball_point_foot).norm() < 1e-15);
  BOOST_TEST((ankle.crankTip(0, 0.0) - Vec3(-0.05, 0.035, 0.30)).norm() < 1e-15);
  // e2 = u × e1 = +z: a positive crank angle raises the tip.
  BOOST_TEST((ankle.crankTip(0, M_PI / 2) - Vec3(0.0, 0.035, 0.35)).norm() < 1e-15);
  Vec2 theta;
  BOOST_TEST(ankle.inverse(Vec2::Zero(), theta) == AnkleStatus::kOk);
  BOOST_TEST(theta.norm() < 1e-12);  // rod lengths were chosen for θ(0) = 0
  BOOST_TEST(ankle.inAnkleRange(Vec2(40 * kDeg, 20 * kDeg)));   // inclusive
  BOOST_TEST(ankle.inAnkleRange(Vec2(40 * kDeg + 1e-12, -40 * kDeg - 1e-12)));  // round-off slack
  BOOST_TEST(!ankle.inAnkleRange(Vec2(40 * kDeg + 1e-6, 0.0)));
  BOOST_TEST(!ankle.inAnkleRange(Vec2(0.0, 21 * kDeg)));
  BOOST_TEST(!ankle.inAnkleRange(Vec2(std::nan(""), 0.0)));
  BOOST_TEST(!ankle.inActuatorRange(Vec2(0.0, -71 * kDeg)));
  BOOST_TEST(std::string(to_string(AnkleStatus::kNearSingular)) == "near_singular");
  BOOST_TEST(std::string(to_string(AnkleStatus::kNotConverged)) == "not_converged");
}

BOOST_AUTO_TEST_CASE(round_trip_and_closure_over_the_range) {
  const AnkleGeometry g = testGeometry();
  const ParallelAnkle ankle(g);
  int solved = 0, outside = 0, out_of_range = 0, max_iter = 0;
  double max_err = 0.0, max_residual = 0.0;
  forEachGridPoint(g, [&](const Vec2& q) {
    Vec2 theta;
    const AnkleStatus s_ik = ankle.inverse(q, theta);
    if (s_ik == AnkleStatus::kOutsideWorkspace) {
      ++outside;
      // This geometry cannot reach the two deep corners (pitch ≲ −36° with
      // |roll| ≳ 36°): one crank would have to pass its dead centre (≈ −80°,
      // already beyond the −70° actuator limit). Nowhere else.
      BOOST_TEST((q[1] < -35 * kDeg && std::abs(q[0]) > 35 * kDeg), "unexpected unreachable q = " << q.transpose());
      return;
    }
    BOOST_TEST_REQUIRE(isSolved(s_ik));
    if (s_ik == AnkleStatus::kOutOfRange) ++out_of_range;
    max_residual = std::max(max_residual, ankle.closureResidual(theta, q).cwiseAbs().maxCoeff());

    Vec2 q_fk;
    int iter = 0;
    const AnkleStatus s_fk = ankle.forward(theta, Vec2::Zero(), q_fk, &iter);  // cold start
    BOOST_TEST(s_fk == s_ik, "q = " << q.transpose() << ": forward " << to_string(s_fk));
    max_err = std::max(max_err, (q_fk - q).cwiseAbs().maxCoeff());
    max_iter = std::max(max_iter, iter);
    ++solved;
  });
  BOOST_TEST_MESSAGE("grid 41x31: solved " << solved << " (out_of_range " << out_of_range << "), outside_workspace "
                                           << outside << "; max |FK(IK(q)) − q| = " << max_err
                                           << " rad, max closure residual = " << max_residual
                                           << " m, max cold-start Newton iterations = " << max_iter);
  BOOST_TEST(solved + outside == 41 * 31);
  BOOST_TEST(outside <= 10);  // 7 for this geometry
  BOOST_TEST(max_err < 1e-9);
  BOOST_TEST(max_residual < 1e-12);
  BOOST_TEST(max_iter <= 8);  // cold start from q = 0 across the whole range
}

BOOST_AUTO_TEST_CASE(jacobian_matches_finite_differences) {
  const AnkleGeometry g = testGeometry();
  const ParallelAnkle ankle(g);
  const double h = 1e-6;
  double max_err = 0.0, max_err_ik = 0.0;
  int checked = 0;
  forEachGridPoint(g, [&](const Vec2& q) {
    Vec2 theta;
    if (!isSolved(ankle.inverse(q, theta))) return;
    Mat2 J;
    BOOST_TEST_REQUIRE(ankle.jacobian(theta, q, J) == AnkleStatus::kOk);
    Mat2 J_fd, Jinv_fd;
    for (int k = 0; k < 2; ++k) {
      const Vec2 dk = h * Vec2::Unit(k);
      Vec2 qp, qm, tp, tm;
      BOOST_TEST_REQUIRE(isSolved(ankle.forward(theta + dk, q, qp)));
      BOOST_TEST_REQUIRE(isSolved(ankle.forward(theta - dk, q, qm)));
      J_fd.col(k) = (qp - qm) / (2 * h);
      // dθ/dq from the closed-form IK must be J_a⁻¹.
      BOOST_TEST_REQUIRE(ankle.inverse(q + dk, tp) != AnkleStatus::kOutsideWorkspace);
      BOOST_TEST_REQUIRE(ankle.inverse(q - dk, tm) != AnkleStatus::kOutsideWorkspace);
      Jinv_fd.col(k) = (tp - tm) / (2 * h);
    }
    max_err = std::max(max_err, (J - J_fd).cwiseAbs().maxCoeff());
    max_err_ik = std::max(max_err_ik, (J * Jinv_fd - Mat2::Identity()).cwiseAbs().maxCoeff());
    ++checked;
  });
  BOOST_TEST_MESSAGE("jacobian: " << checked << " points, max |J − J_fd| = " << max_err
                                  << ", max |J·(dθ/dq)_fd − I| = " << max_err_ik);
  BOOST_TEST(checked > 1200);
  BOOST_TEST(max_err < 1e-6);
  BOOST_TEST(max_err_ik < 1e-6);
}

BOOST_AUTO_TEST_CASE(torque_maps_by_virtual_work) {
  const ParallelAnkle ankle(testGeometry());
  const Vec2 qs[] = {Vec2::Zero(), Vec2(0.5, -0.4), Vec2(-0.6, 0.3), Vec2(0.2, -0.65)};
  for (const Vec2& q : qs) {
    Vec2 theta;
    BOOST_TEST_REQUIRE(isSolved(ankle.inverse(q, theta)));
    Mat2 J;
    BOOST_TEST_REQUIRE(ankle.jacobian(theta, q, J) == AnkleStatus::kOk);
    const Vec2 theta_dot(1.3, -0.7);  // [rad/s]
    const Vec2 q_dot = J * theta_dot;
    const Vec2 tau_q(12.0, -30.0);    // [N·m]
    const Vec2 tau_theta = ParallelAnkle::actuatorTorque(J, tau_q);
    const double p_act = tau_theta.dot(theta_dot), p_ankle = tau_q.dot(q_dot);  // power [W]
    BOOST_TEST(std::abs(p_act - p_ankle) < 1e-12 * std::max(1.0, std::abs(p_ankle)));
    BOOST_TEST((ParallelAnkle::ankleTorque(J, tau_theta) - tau_q).norm() < 1e-12 * tau_q.norm());
    BOOST_TEST((ParallelAnkle::actuatorTorque(J, ParallelAnkle::ankleTorque(J, tau_q)) - tau_q).norm() <
               1e-12 * tau_q.norm());
  }
}

BOOST_AUTO_TEST_CASE(warm_started_tracking_iterations) {
  // A 1 kHz trajectory sweeping the range: the warm start is the previous tick.
  const ParallelAnkle ref(testGeometry());
  ParallelAnkle ankle(testGeometry());
  int max_iter = 0;
  double max_err = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const double t = k * 1e-3;
    const Vec2 q(0.6 * std::sin(2 * M_PI * 0.7 * t), -0.25 + 0.4 * std::sin(2 * M_PI * 1.1 * t + 0.3));
    Vec2 theta, q_fk;
    BOOST_TEST_REQUIRE(isSolved(ref.inverse(q, theta)));
    int iter = 0;
    BOOST_TEST_REQUIRE(isSolved(ankle.forward(theta, q_fk, &iter)));
    BOOST_TEST_REQUIRE((ankle.warmStart() - q_fk).norm() == 0.0);
    max_iter = std::max(max_iter, iter);
    max_err = std::max(max_err, (q_fk - q).cwiseAbs().maxCoeff());
  }
  BOOST_TEST_MESSAGE("warm-started 1 kHz tracking: max iterations " << max_iter << ", max error " << max_err);
  // Δq ≈ 3 mrad per tick → steps ~3e-3, 1e-5, 1e-9, then < 1e-10: ≤ 4.
  BOOST_TEST(max_iter <= 4);
  BOOST_TEST(max_err < 1e-9);
}

BOOST_AUTO_TEST_CASE(status_paths) {
  ParallelAnkle ankle(testGeometry());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Vec2 sentinel(0.123, -0.456);

  // Roll 1.5 rad (86°) is still assemblable for this geometry, only beyond the
  // ±40° roll limit; adding pitch −0.7 swings chain b's ball point out of reach.
  Vec2 theta = sentinel;
  BOOST_TEST(ankle.inverse(Vec2(1.5, 0.0), theta) == AnkleStatus::kOutOfRange);
  BOOST_TEST(ankle.closureResidual(theta, Vec2(1.5, 0.0)).cwiseAbs().maxCoeff() < 1e-12);
  theta = sentinel;
  BOOST_TEST(ankle.inverse(Vec2(1.5, -0.7), theta) == AnkleStatus::kOutsideWorkspace);
  BOOST_TEST((theta - sentinel).norm() == 0.0);  // left untouched

  // Reachable, but beyond the ankle limit (roll 45°): solved, θ written.
  BOOST_TEST(ankle.inverse(Vec2(45 * kDeg, 0.0), theta) == AnkleStatus::kOutOfRange);
  BOOST_TEST(ankle.closureResidual(theta, Vec2(45 * kDeg, 0.0)).cwiseAbs().maxCoeff() < 1e-12);

  // In the ankle range, but crank b beyond −70°.
  const Vec2 q_deep(38 * kDeg, -36 * kDeg);
  BOOST_TEST(ankle.inAnkleRange(q_deep));
  BOOST_TEST(ankle.inverse(q_deep, theta) == AnkleStatus::kOutOfRange);
  BOOST_TEST(theta[1] < -70 * kDeg);
  Vec2 q_fk;
  BOOST_TEST(ankle.forward(theta, Vec2::Zero(), q_fk) == AnkleStatus::kOutOfRange);
  BOOST_TEST((q_fk - q_deep).cwiseAbs().maxCoeff() < 1e-9);

  // Crank angles no foot pose can satisfy: a failure, and q is the guess.
  const Vec2 guess(0.1, -0.1);
  const AnkleStatus s_far = ankle.forward(Vec2(1.2, -1.2), guess, q_fk);
  BOOST_TEST_MESSAGE("forward((1.2, −1.2)) → " << to_string(s_far));
  BOOST_TEST(!isSolved(s_far));
  BOOST_TEST((q_fk - guess).norm() == 0.0);

  // Non-finite input: non-ok status, finite output.
  BOOST_TEST(ankle.inverse(Vec2(nan, 0.0), theta) == AnkleStatus::kOutsideWorkspace);
  BOOST_TEST(theta.allFinite());
  BOOST_TEST(ankle.forward(Vec2(nan, 0.0), guess, q_fk) == AnkleStatus::kOutsideWorkspace);
  BOOST_TEST((q_fk - guess).norm() == 0.0);
  BOOST_TEST(ankle.forward(Vec2(0.0, 0.0), Vec2(0.0, nan), q_fk) == AnkleStatus::kOutsideWorkspace);
  BOOST_TEST(q_fk.allFinite());
  Mat2 J;
  BOOST_TEST(ankle.jacobian(Vec2(0.0, std::numeric_limits<double>::infinity()), Vec2::Zero(), J) ==
             AnkleStatus::kOutsideWorkspace);
  BOOST_TEST(J.allFinite());

  // The warm start moves only on success.
  BOOST_TEST(ankle.inverse(Vec2(0.2, 0.1), theta) == AnkleStatus::kOk);
  BOOST_TEST(ankle.forward(theta, q_fk) == AnkleStatus::kOk);
  const Vec2 warm = ankle.warmStart();
  BOOST_TEST((warm - Vec2(0.2, 0.1)).cwiseAbs().maxCoeff() < 1e-9);
  BOOST_TEST(ankle.forward(Vec2(nan, nan), q_fk) == AnkleStatus::kOutsideWorkspace);
  BOOST_TEST((ankle.warmStart() - warm).norm() == 0.0);
  BOOST_TEST((q_fk - warm).norm() == 0.0);

  // Crank a at dead centre (crank along A→C, so its tip velocity is ⊥ the rod):
  // J_θ,aa = 0 is flagged, and J_a stays finite. (The Jacobian is evaluated at
  // (θ, q) as given; closure is not required for this check.)
  const Vec3 AC = ankle.ballPoint(0, Vec2::Zero()) - testGeometry().chain_a.axis_point_shank;  // (−0.05, 0, −0.3)
  const double theta_dc = std::atan2(AC.z(), -AC.x());  // B − A = r(−cos θ, 0, sin θ) ∥ AC
  BOOST_TEST(ankle.jacobian(Vec2(theta_dc, 0.0), Vec2::Zero(), J) == AnkleStatus::kNearSingular);
  BOOST_TEST(J.allFinite());
  BOOST_TEST(J.col(0).norm() < 1e-12);
}

BOOST_AUTO_TEST_CASE(geometry_validation) {
  using E = std::invalid_argument;
  auto with = [](auto edit) {
    AnkleGeometry g = testGeometry();
    edit(g);
    return g;
  };
  BOOST_CHECK_EXCEPTION(ParallelAnkle(with([](AnkleGeometry& g) { g.chain_a.rod_length = -0.1; })), E,
                        messageHas<E>("AnkleGeometry.chain_a.rod_length = -0.1: expected > 0"));
  BOOST_CHECK_EXCEPTION(ParallelAnkle(with([](AnkleGeometry& g) { g.chain_b.crank_radius = 0.0; })), E,
                        messageHas<E>("chain_b.crank_radius"));
  BOOST_CHECK_EXCEPTION(ParallelAnkle(with([](AnkleGeometry& g) { g.chain_a.axis_dir_shank.setZero(); })), E,
                        messageHas<E>("chain_a.axis_dir_shank"));
  BOOST_CHECK_EXCEPTION(
      ParallelAnkle(with([](AnkleGeometry& g) { g.chain_b.crank_zero_dir_shank = Vec3(0.0, -2.0, 1e-5); })), E,
      messageHas<E>("chain_b.crank_zero_dir_shank"));
  BOOST_CHECK_EXCEPTION(ParallelAnkle(with([](AnkleGeometry& g) { g.chain_a.ball_point_foot.setZero(); })), E,
                        messageHas<E>("chain_a.ball_point_foot"));
  BOOST_CHECK_EXCEPTION(ParallelAnkle(with([](AnkleGeometry& g) { g.chain_a.axis_point_shank.x() = NAN; })), E,
                        messageHas<E>("chain_a.axis_point_shank"));
  BOOST_CHECK_EXCEPTION(ParallelAnkle(with([](AnkleGeometry& g) { std::swap(g.roll_min, g.roll_max); })), E,
                        messageHas<E>("roll_min"));
  BOOST_CHECK_EXCEPTION(ParallelAnkle(with([](AnkleGeometry& g) { g.crank_max = g.crank_min; })), E,
                        messageHas<E>("crank_min"));
  // A rod far too long cannot close the loop at q = 0.
  BOOST_CHECK_EXCEPTION(ParallelAnkle(with([](AnkleGeometry& g) { g.chain_b.rod_length = 1.0; })), E,
                        messageHas<E>("chain_b.rod_length = 1: expected a length that closes the loop"));
  // Both rods on the same ball point and the same line: J_x singular at q = 0.
  BOOST_CHECK_EXCEPTION(ParallelAnkle(with([](AnkleGeometry& g) { g.chain_b = g.chain_a; })), E,
                        messageHas<E>("singular at q = 0"));

  // Directions are normalized, e1 is made ⊥ u.
  const ParallelAnkle ankle(with([](AnkleGeometry& g) {
    g.chain_a.axis_dir_shank = Vec3(0.0, 2.0, 0.0);
    g.chain_a.crank_zero_dir_shank = Vec3(-3.0, 0.3, 0.0);
  }));
  BOOST_TEST((ankle.geometry().chain_a.axis_dir_shank - Vec3::UnitY()).norm() < 1e-15);
  BOOST_TEST((ankle.geometry().chain_a.crank_zero_dir_shank + Vec3::UnitX()).norm() < 1e-15);
}

BOOST_AUTO_TEST_CASE(no_heap_allocation_per_call) {
  ParallelAnkle ankle(testGeometry());
  const ParallelAnkle& cankle = ankle;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Vec2 theta, q, sink = Vec2::Zero();
  Mat2 J;
  int statuses = 0;
  const long before = heapAllocations();
  for (int k = 0; k < 1000; ++k) {
    const Vec2 q_ref(0.5 * std::sin(0.01 * k), -0.2 + 0.3 * std::cos(0.013 * k));
    statuses += static_cast<int>(cankle.inverse(q_ref, theta));
    statuses += static_cast<int>(ankle.forward(theta, q));
    statuses += static_cast<int>(cankle.forward(theta, Vec2::Zero(), q));
    statuses += static_cast<int>(cankle.jacobian(theta, q, J));
    sink += ParallelAnkle::actuatorTorque(J, q) + ParallelAnkle::ankleTorque(J, q) + cankle.closureResidual(theta, q);
  }
  // Failure paths too.
  statuses += static_cast<int>(cankle.inverse(Vec2(1.5, -0.7), theta));
  statuses += static_cast<int>(cankle.forward(Vec2(1.2, -1.2), Vec2::Zero(), q));
  statuses += static_cast<int>(ankle.forward(Vec2(nan, 0.0), q));
  statuses += static_cast<int>(cankle.jacobian(Vec2(nan, 0.0), q, J));
  const long after = heapAllocations();
  BOOST_TEST(after == before);
  BOOST_TEST(sink.allFinite());
  BOOST_TEST(statuses > 0);  // the failure paths returned non-ok (and keeps the loop observable)

  // The counter itself works.
  const long c0 = heapAllocations();
  auto* p = new double(1.0);
  delete p;
  BOOST_TEST(heapAllocations() > c0);
}
