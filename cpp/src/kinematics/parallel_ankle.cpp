// ParallelAnkle — see the header for the mechanism, the closed-form IK and the
// Jacobian derivation. Everything per-call works on fixed-size Eigen types:
// no allocation, no exception (only the constructor throws).
#include "poise/kinematics/parallel_ankle.hpp"

#include <Eigen/Geometry>  // cross products
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace poise {

const char* to_string(AnkleStatus s) {
  switch (s) {
    case AnkleStatus::kOk: return "ok";
    case AnkleStatus::kOutsideWorkspace: return "outside_workspace";
    case AnkleStatus::kNearSingular: return "near_singular";
    case AnkleStatus::kOutOfRange: return "out_of_range";
    case AnkleStatus::kNotConverged: return "not_converged";
  }
  return "unknown";
}

namespace {

// Rotation pieces from the sines/cosines, shared by the IK, FK and Jacobian so
// each evaluates the trigonometry once.
struct FootTrig {
  double cr, sr, cp, sp;
  explicit FootTrig(const Vec2& q)
      : cr(std::cos(q[0])), sr(std::sin(q[0])), cp(std::cos(q[1])), sp(std::sin(q[1])) {}
  // R = Ry(pitch)·Rx(roll) = [[cp, sp sr, sp cr], [0, cr, −sr], [−sp, cp sr, cp cr]].
  Vec3 rotate(const Vec3& c) const {
    return Vec3(cp * c.x() + sp * (sr * c.y() + cr * c.z()),
                cr * c.y() - sr * c.z(),
                -sp * c.x() + cp * (sr * c.y() + cr * c.z()));
  }
  // First column of J_ω: the roll axis Ry(pitch)·x̂ in the shank frame (the
  // second column is ŷ, the pitch axis).
  Vec3 rollAxis() const { return Vec3(cp, 0.0, -sp); }
};

// Row of J_x (= ∂f_i/∂q): (C × s)ᵀ J_ω with J_ω = [roll axis, ŷ].
inline Eigen::RowVector2d jxRow(const Vec3& C, const Vec3& s, const Vec3& roll_axis) {
  const Vec3 w = C.cross(s);
  return Eigen::RowVector2d(w.dot(roll_axis), w.y());
}

std::string vecStr(const Vec3& v) {
  std::ostringstream os;
  os << '(' << v.x() << ", " << v.y() << ", " << v.z() << ')';
  return os.str();
}

[[noreturn]] void fail(const std::string& field, const std::string& value, const std::string& expected) {
  throw std::invalid_argument("AnkleGeometry." + field + " = " + value + ": expected " + expected);
}

std::string num(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

void checkChain(AnkleChain& ch, const std::string& name) {
  if (!ch.axis_point_shank.allFinite())
    fail(name + ".axis_point_shank", vecStr(ch.axis_point_shank), "finite");
  if (!ch.ball_point_foot.allFinite())
    fail(name + ".ball_point_foot", vecStr(ch.ball_point_foot), "finite");
  if (!(std::isfinite(ch.crank_radius) && ch.crank_radius > 0.0))
    fail(name + ".crank_radius", num(ch.crank_radius), "> 0");
  if (!(std::isfinite(ch.rod_length) && ch.rod_length > 0.0))
    fail(name + ".rod_length", num(ch.rod_length), "> 0");
  // The lever arm of the ball joint about the universal-joint centre scales the
  // det J_x measure; zero means the rod cannot exert any ankle torque.
  if (!(ch.ball_point_foot.norm() > 1e-9))
    fail(name + ".ball_point_foot", vecStr(ch.ball_point_foot), "away from the universal-joint centre (|c| > 0)");

  const double un = ch.axis_dir_shank.norm();
  if (!(std::isfinite(un) && un > 1e-12))
    fail(name + ".axis_dir_shank", vecStr(ch.axis_dir_shank), "a finite non-zero direction");
  const Vec3 u = ch.axis_dir_shank / un;

  const double en = ch.crank_zero_dir_shank.norm();
  if (!(std::isfinite(en) && en > 1e-12))
    fail(name + ".crank_zero_dir_shank", vecStr(ch.crank_zero_dir_shank), "a finite non-zero direction");
  // Gram–Schmidt: keep the component ⊥ u; reject a direction within ~0.06° of u.
  const Vec3 e1 = ch.crank_zero_dir_shank / en - u.dot(ch.crank_zero_dir_shank / en) * u;
  if (!(e1.norm() > 1e-3))
    fail(name + ".crank_zero_dir_shank", vecStr(ch.crank_zero_dir_shank),
         "not parallel to axis_dir_shank " + vecStr(ch.axis_dir_shank));
  ch.axis_dir_shank = u;
  ch.crank_zero_dir_shank = e1.normalized();
}

void checkLimits(double lo, double hi, const std::string& lo_name, const std::string& hi_name) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi))
    fail(lo_name, num(lo), "finite and < " + hi_name + " = " + num(hi));
}

}  // namespace

ParallelAnkle::ParallelAnkle(const AnkleGeometry& geometry) : geometry_(geometry) {
  checkChain(geometry_.chain_a, "chain_a");
  checkChain(geometry_.chain_b, "chain_b");
  checkLimits(geometry_.roll_min, geometry_.roll_max, "roll_min", "roll_max");
  checkLimits(geometry_.pitch_min, geometry_.pitch_max, "pitch_min", "pitch_max");
  checkLimits(geometry_.crank_min, geometry_.crank_max, "crank_min", "crank_max");
  for (int i = 0; i < 2; ++i)
    e2_[i] = chain(i).axis_dir_shank.cross(chain(i).crank_zero_dir_shank);
  inv_lever_ = 1.0 / (geometry_.chain_a.ball_point_foot.norm() * geometry_.chain_b.ball_point_foot.norm());

  // The mechanism must assemble at the neutral pose, per chain (so the message
  // can say which chain), and must not be singular there.
  const FootTrig t0(Vec2::Zero());
  for (int i = 0; i < 2; ++i) {
    const AnkleChain& ch = chain(i);
    const Vec3 d = t0.rotate(ch.ball_point_foot) - ch.axis_point_shank;
    const double a = -d.dot(ch.crank_zero_dir_shank), b = -d.dot(e2_[i]);
    const double r = ch.crank_radius, l = ch.rod_length;
    const double c = (l * l - r * r - d.squaredNorm()) / (2.0 * r);
    if (!(a * a + b * b - c * c >= 0.0)) {
      const std::string name = i == 0 ? "chain_a" : "chain_b";
      // |B − C|² = r² + |d|² − 2 r (a cos θ + b sin θ) spans r² + |d|² ∓ 2 r √(a²+b²).
      const double h = std::hypot(a, b), m = r * r + d.squaredNorm();
      fail(name + ".rod_length", num(l),
           "a length that closes the loop at q = 0 (the crank reaches |B − C| in [" +
               num(std::sqrt(std::max(0.0, m - 2.0 * r * h))) + ", " + num(std::sqrt(m + 2.0 * r * h)) +
               "] m with the other " + name + " fields)");
    }
  }
  Vec2 theta0;
  const AnkleStatus s_ik = inverse(Vec2::Zero(), theta0);
  if (s_ik == AnkleStatus::kOutsideWorkspace)  // unreachable after the checks above; kept as a guard
    throw std::invalid_argument("AnkleGeometry: inverse(q = 0) failed: " + std::string(to_string(s_ik)));
  Mat2 J;
  if (jacobian(theta0, Vec2::Zero(), J) == AnkleStatus::kNearSingular)
    throw std::invalid_argument(
        "AnkleGeometry.chain_a/chain_b: singular at q = 0 (θ = (" + num(theta0[0]) + ", " + num(theta0[1]) +
        ") rad): check ball_point_foot, axis_point_shank and crank_zero_dir_shank of both chains");
}

Mat3 ParallelAnkle::footRotation(const Vec2& q) {
  const FootTrig t(q);
  Mat3 R;
  R << t.cp, t.sp * t.sr, t.sp * t.cr,
       0.0,  t.cr,        -t.sr,
       -t.sp, t.cp * t.sr, t.cp * t.cr;
  return R;
}

Vec3 ParallelAnkle::crankTip(int i, double theta) const {
  const AnkleChain& ch = chain(i);
  const int k = i == 0 ? 0 : 1;
  return ch.axis_point_shank +
         ch.crank_radius * (std::cos(theta) * ch.crank_zero_dir_shank + std::sin(theta) * e2_[k]);
}

Vec3 ParallelAnkle::ballPoint(int i, const Vec2& q) const {
  return FootTrig(q).rotate(chain(i).ball_point_foot);
}

bool ParallelAnkle::inAnkleRange(const Vec2& q) const {
  // Written so that NaN compares false.
  const double e = kRangeTolerance;
  return q[0] >= geometry_.roll_min - e && q[0] <= geometry_.roll_max + e &&
         q[1] >= geometry_.pitch_min - e && q[1] <= geometry_.pitch_max + e;
}

bool ParallelAnkle::inActuatorRange(const Vec2& theta) const {
  const double lo = geometry_.crank_min - kRangeTolerance, hi = geometry_.crank_max + kRangeTolerance;
  return theta[0] >= lo && theta[0] <= hi && theta[1] >= lo && theta[1] <= hi;
}

AnkleStatus ParallelAnkle::inverse(const Vec2& q, Vec2& theta) const {
  if (!q.allFinite()) return AnkleStatus::kOutsideWorkspace;
  const FootTrig t(q);
  Vec2 th;
  for (int i = 0; i < 2; ++i) {
    const AnkleChain& ch = chain(i);
    const Vec3 d = t.rotate(ch.ball_point_foot) - ch.axis_point_shank;  // C − A
    const double a = -d.dot(ch.crank_zero_dir_shank);
    const double b = -d.dot(e2_[i]);
    const double r = ch.crank_radius, l = ch.rod_length;
    const double c = (l * l - r * r - d.squaredNorm()) / (2.0 * r);
    const double h2 = a * a + b * b;
    const double disc = h2 - c * c;
    // h2 ≈ 0: C on the crank axis, θ undetermined — treat as unreachable.
    if (!(disc >= 0.0) || !(h2 > 1e-18)) return AnkleStatus::kOutsideWorkspace;
    const double sq = std::sqrt(disc);
    // sin θ and cos θ of the seed's branch, both scaled by a²+b² > 0 (atan2
    // does not need the division).
    th[i] = std::atan2(b * c - a * sq, a * c + b * sq);
  }
  theta = th;
  return inAnkleRange(q) && inActuatorRange(th) ? AnkleStatus::kOk : AnkleStatus::kOutOfRange;
}

AnkleStatus ParallelAnkle::forward(const Vec2& theta, const Vec2& q_guess, Vec2& q_out,
                                   int* iterations) const {
  if (iterations) *iterations = 0;
  const Vec2 q0 = q_guess.allFinite() ? q_guess : Vec2::Zero();
  q_out = q0;
  if (!theta.allFinite() || !q_guess.allFinite()) return AnkleStatus::kOutsideWorkspace;

  const Vec3 B[2] = {crankTip(0, theta[0]), crankTip(1, theta[1])};
  const Vec3 c_foot[2] = {geometry_.chain_a.ball_point_foot, geometry_.chain_b.ball_point_foot};
  const double l2[2] = {geometry_.chain_a.rod_length * geometry_.chain_a.rod_length,
                        geometry_.chain_b.rod_length * geometry_.chain_b.rod_length};
  // Residual g_i = (|C_i − B_i|² − l_i²)/2: no square root or division per
  // iteration. ∂g_i/∂q = |C_i − B_i| · (row i of J_x) ≈ l_i · J_x row i, so the
  // singularity measure divides det by l_a l_b as well as |c_a||c_b|.
  const double det_scale = inv_lever_ / (geometry_.chain_a.rod_length * geometry_.chain_b.rod_length);

  Vec2 q = q0;
  Vec2 e2 = Vec2::Zero();  // |C_i − B_i|² of the last evaluation [m²]
  for (int k = 1; k <= kMaxNewtonIterations; ++k) {
    if (iterations) *iterations = k;
    const FootTrig t(q);
    const Vec3 roll_axis = t.rollAxis();
    Mat2 J;
    Vec2 g;
    for (int i = 0; i < 2; ++i) {
      const Vec3 C = t.rotate(c_foot[i]);
      const Vec3 e = C - B[i];
      e2[i] = e.squaredNorm();
      g[i] = 0.5 * (e2[i] - l2[i]);
      J.row(i) = jxRow(C, e, roll_axis);
    }
    const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
    if (!(std::abs(det) * det_scale >= kSingularThreshold)) return AnkleStatus::kNearSingular;
    // Δq = −J⁻¹ g, closed-form 2×2 inverse.
    const double inv_det = 1.0 / det;
    Vec2 dq(inv_det * (J(0, 1) * g[1] - J(1, 1) * g[0]), inv_det * (J(1, 0) * g[0] - J(0, 0) * g[1]));
    const double step = dq.cwiseAbs().maxCoeff();
    if (step > kMaxStep) dq *= kMaxStep / step;
    q += dq;
    if (step < kTolerance) {
      if (!q.allFinite()) return AnkleStatus::kOutsideWorkspace;
      q_out = q;
      return inAnkleRange(q) && inActuatorRange(theta) ? AnkleStatus::kOk : AnkleStatus::kOutOfRange;
    }
  }
  // Cap reached: a loop that (nearly) closes is "slow", otherwise unreachable.
  const double f0 = std::sqrt(e2[0]) - geometry_.chain_a.rod_length;
  const double f1 = std::sqrt(e2[1]) - geometry_.chain_b.rod_length;
  return std::max(std::abs(f0), std::abs(f1)) <= kClosureTolerance ? AnkleStatus::kNotConverged
                                                                    : AnkleStatus::kOutsideWorkspace;
}

AnkleStatus ParallelAnkle::forward(const Vec2& theta, Vec2& q_out, int* iterations) {
  const AnkleStatus s = forward(theta, q_warm_, q_out, iterations);
  if (s == AnkleStatus::kOk || s == AnkleStatus::kOutOfRange) q_warm_ = q_out;
  return s;
}

AnkleStatus ParallelAnkle::jacobian(const Vec2& theta, const Vec2& q, Mat2& J_a) const {
  if (!theta.allFinite() || !q.allFinite()) {
    J_a.setZero();
    return AnkleStatus::kOutsideWorkspace;
  }
  const FootTrig t(q);
  const Vec3 roll_axis = t.rollAxis();
  Mat2 Jx;
  Vec2 jt;  // diagonal of J_θ [m]
  bool singular = false;
  for (int i = 0; i < 2; ++i) {
    const AnkleChain& ch = chain(i);
    const double ct = std::cos(theta[i]), st = std::sin(theta[i]);
    const Vec3 rad = ch.crank_radius * (ct * ch.crank_zero_dir_shank + st * e2_[i]);  // B − A
    // u × (B − A) = r (cos θ e2 − sin θ e1) since u × e2 = −e1.
    const Vec3 tip_vel = ch.crank_radius * (ct * e2_[i] - st * ch.crank_zero_dir_shank);
    const Vec3 C = t.rotate(ch.ball_point_foot);
    const Vec3 e = C - (ch.axis_point_shank + rad);
    const double n = e.norm();
    if (!(n > 1e-12)) {
      J_a.setZero();
      return AnkleStatus::kNearSingular;
    }
    const Vec3 s = e / n;
    Jx.row(i) = jxRow(C, s, roll_axis);
    jt[i] = s.dot(tip_vel);
    singular = singular || !(std::abs(jt[i]) / ch.crank_radius >= kSingularThreshold);
  }
  const double det = Jx(0, 0) * Jx(1, 1) - Jx(0, 1) * Jx(1, 0);
  singular = singular || !(std::abs(det) * inv_lever_ >= kSingularThreshold);
  if (det == 0.0) {
    J_a.setZero();
    return AnkleStatus::kNearSingular;
  }
  // J_a = J_x⁻¹ J_θ (G = I): adjugate / det, columns scaled by the diagonal J_θ.
  J_a << Jx(1, 1) * jt[0], -Jx(0, 1) * jt[1],
         -Jx(1, 0) * jt[0], Jx(0, 0) * jt[1];
  J_a /= det;
  return singular ? AnkleStatus::kNearSingular : AnkleStatus::kOk;
}

Vec2 ParallelAnkle::closureResidual(const Vec2& theta, const Vec2& q) const {
  const FootTrig t(q);
  return Vec2((crankTip(0, theta[0]) - t.rotate(geometry_.chain_a.ball_point_foot)).norm() -
                  geometry_.chain_a.rod_length,
              (crankTip(1, theta[1]) - t.rotate(geometry_.chain_b.ball_point_foot)).norm() -
                  geometry_.chain_b.rod_length);
}

}  // namespace poise
