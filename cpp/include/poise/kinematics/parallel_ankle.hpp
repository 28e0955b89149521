// ParallelAnkle — kinematics of the 2-DOF closed-chain ankle (Parallel Ankle Kinematics and Momentum Coordination §2).
//
// Mechanism (all vectors in the shank frame, origin at the universal-joint
// centre U, x forward, y left, z up along the shank in the nominal stance):
//   foot:      hangs on a universal joint, R_shank_foot(q) = Ry(pitch)·Rx(roll),
//              q = [roll, pitch].
//   chain i:   actuator axis through point A_i with unit direction u_i, mounted
//              at the knee (the two axes are not coaxial); a crank of radius
//              r_i whose tip at angle θ_i is
//                  B_i(θ_i) = A_i + r_i (cos θ_i e1_i + sin θ_i e2_i),
//              e1_i = crank direction at θ_i = 0 (⊥ u_i), e2_i = u_i × e1_i;
//              a rod of length l_i from B_i to the ball joint on the foot,
//                  C_i(q) = R_shank_foot(q) c_i   (c_i fixed in the foot frame).
//   loop closure:  |B_i(θ_i) − C_i(q)|² = l_i²,  i ∈ {a, b}.
//
// Inverse kinematics (closed form, Parallel Ankle Kinematics and Momentum Coordination): with d_i = C_i(q) − A_i,
//   a = −d_i·e1_i     (= (r_C − r_A)_x for a crank pointing backward, e1 = −x)
//   b = −d_i·e2_i     (= (r_A − r_C)_z for that crank, e2 = +z)
//   c = (l_i² − r_i² − |d_i|²) / (2 r_i)     (from the rod length |B_i C_i| = l_i)
// closure becomes a cos θ + b sin θ = c and
//   θ_i = arcsin((b c − a √(a²+b²−c²)) / (a²+b²)),
// the assembly branch of the seed; evaluated as atan2 of the sine and cosine of
// that branch so it stays exact near ±90°.
//
// Velocity (seed notation ẋ_a = J_a θ̇, J_a = J_x⁻¹ J_θ G): with the rod unit
// vector s_i = (C_i − B_i)/l_i, rigidity s_i·(v_C − v_B) = 0 gives
//   J_x row i = (C_i × s_i)ᵀ J_ω(q),  J_ω = [Ry(pitch) x̂, ŷ]  (ω = J_ω q̇)
//   J_θ       = diag(s_i · (u_i × (B_i − A_i)))
//   G         = I₂  (encoders measure the crank angles; a motor-side encoder
//                    would put the transmission ratio here).
// Torques by virtual work τ_θ·θ̇ = τ_q·q̇:  τ_θ = J_aᵀ τ_q,  τ_q = J_a⁻ᵀ τ_θ.
// (The implementation normalizes s_i by the actual |C_i − B_i|, which equals
// l_i on the closure manifold and keeps s_i a unit vector off it.)
//
// Forward kinematics: Newton on g_i(q) = (|C_i(q) − B_i|² − l_i²)/2 (θ fixed),
// whose Jacobian ∂g_i/∂q = ((C_i × (C_i − B_i))ᵀ J_ω) is row i of J_x scaled by
// |C_i − B_i| (≈ l_i) — no square root or division per iteration; the step is
// limited to kMaxStep so a far-off guess cannot jump to the other assembly mode.
//
// Singularity measures (dimensionless, both in [−1, 1], 1 = best):
//   det J_x / (|c_a| |c_b|)   — |row i of J_x| ≤ |C_i| = |c_i| because J_ω has
//                               orthonormal columns; → 0 when the two rods'
//                               constraint moments become parallel (the foot
//                               gains an uncontrolled motion, J_a → ∞);
//   J_θ,ii / r_i              — cosine between rod and crank-tip velocity; → 0
//                               at a crank dead centre (J_a loses rank; this is
//                               also where the IK discriminant a²+b²−c² → 0).
#pragma once

#include <Eigen/LU>  // Mat2::inverse() in ankleTorque (fixed-size, closed form)

#include "poise/common/fields.hpp"
#include "poise/common/types.hpp"

namespace poise {

/// One actuated chain (crank → rod → ball joint on the foot). Shank frame, SI.
struct AnkleChain {
  Vec3 axis_point_shank{Vec3::Zero()};  ///< A: a point on the actuator axis [m]
  Vec3 axis_dir_shank{Vec3::UnitY()};   ///< u: actuator axis direction (normalized on construction)
  Vec3 crank_zero_dir_shank{-Vec3::UnitX()};  ///< e1: crank direction at θ = 0 (made ⊥ u)
  double crank_radius{0.05};            ///< r [m]
  double rod_length{0.30};              ///< l [m]
  Vec3 ball_point_foot{Vec3::Zero()};   ///< c: rod's ball joint on the foot, foot frame [m]

  template <class V>
  static void fields(V& v) {
    using C = AnkleChain;
    v("axis_point_shank", &C::axis_point_shank, field::any(), "m", "A: a point on the actuator axis, shank frame");
    v("axis_dir_shank", &C::axis_dir_shank, field::any(), "", "u: the actuator axis direction, shank frame (normalized)");
    v("crank_zero_dir_shank", &C::crank_zero_dir_shank, field::any(), "",
      "e1: the crank's direction at θ = 0, shank frame (made ⊥ u)");
    v("crank_radius", &C::crank_radius, field::positive("a length > 0 m"), "m", "r: the crank's radius");
    v("rod_length", &C::rod_length, field::positive("a length > 0 m"), "m", "l: the rod's length");
    v("ball_point_foot", &C::ball_point_foot, field::any(), "m", "c: the rod's ball joint on the foot, foot frame");
  }
};

/// Geometry and limits of one ankle. Built once at configure time.
struct AnkleGeometry {
  AnkleChain chain_a;
  AnkleChain chain_b;
  double roll_min{-0.6981317007977318}, roll_max{0.6981317007977318};   ///< ±40°
  double pitch_min{-0.6981317007977318}, pitch_max{0.3490658503988659}; ///< −40°…+20°
  double crank_min{-1.2217304763960306}, crank_max{0.8726646259971648}; ///< −70°…+50°

  template <class V>
  static void fields(V& v) {
    using C = AnkleGeometry;
    v("chain_a", &C::chain_a, field::any(), "", "the first actuated chain (crank, rod, ball joint)");
    v("chain_b", &C::chain_b, field::any(), "", "the second actuated chain");
    v("roll_min", &C::roll_min, field::finite("an angle in rad"), "rad", "the ankle roll's lower limit");
    v("roll_max", &C::roll_max, field::finite("an angle in rad"), "rad", "its upper limit; > roll_min");
    v("pitch_min", &C::pitch_min, field::finite("an angle in rad"), "rad", "the ankle pitch's lower limit");
    v("pitch_max", &C::pitch_max, field::finite("an angle in rad"), "rad", "its upper limit; > pitch_min");
    v("crank_min", &C::crank_min, field::finite("an angle in rad"), "rad", "both cranks' lower limit");
    v("crank_max", &C::crank_max, field::finite("an angle in rad"), "rad", "both cranks' upper limit; > crank_min");
  }
};

/// Outcome of an ankle computation. Never thrown; RT code branches on it.
enum class AnkleStatus : std::uint8_t {
  kOk = 0,
  kOutsideWorkspace,   ///< no real solution (IK: a²+b² < c²) or FK did not close the loop
  kNearSingular,       ///< |det J_x| or |J_θ,ii| below the singularity threshold
  kOutOfRange,         ///< solved, but an angle is beyond its ankle/actuator limit
  kNotConverged,       ///< FK Newton hit the iteration cap before the tolerance
};

const char* to_string(AnkleStatus s);

/// Parallel-ankle kinematics. Immutable after construction except for the FK
/// warm start (`forward` remembers its last converged solution).
/// All per-call methods are RT-safe: no allocation, no exception.
class ParallelAnkle {
 public:
  /// Validates the geometry (positive lengths, non-degenerate axes, assembly
  /// possible at q = 0); throws std::invalid_argument naming the field otherwise.
  explicit ParallelAnkle(const AnkleGeometry& geometry);

  const AnkleGeometry& geometry() const { return geometry_; }

  /// Orientation of the foot in the shank frame: Ry(pitch)·Rx(roll).
  static Mat3 footRotation(const Vec2& q_roll_pitch);

  /// Closed-form inverse kinematics q → θ [rad]. Status kOutsideWorkspace when
  /// a chain cannot close (a²+b² < c²) or q is not finite — θ is then left
  /// unchanged; kOutOfRange if q or θ is beyond its limit (θ still set).
  AnkleStatus inverse(const Vec2& q_roll_pitch, Vec2& theta) const;

  /// Forward kinematics θ → q by Newton on the loop-closure equations, warm
  /// started from `q_guess`; stops when the step |Δq|∞ < kTolerance [rad].
  /// Status: kOk / kOutOfRange (converged; q or θ beyond a limit) with q set;
  /// kOutsideWorkspace (non-finite input, or the cap was hit with a closure
  /// residual > kClosureTolerance: the loop does not close), kNotConverged (cap
  /// hit with a small residual), kNearSingular (det J_x measure below
  /// kSingularThreshold at an iterate). On any failure q_roll_pitch = q_guess
  /// (zero if q_guess is not finite): the output is always finite.
  /// `iterations` (optional) receives the number of Newton steps taken.
  AnkleStatus forward(const Vec2& theta, const Vec2& q_guess, Vec2& q_roll_pitch,
                      int* iterations = nullptr) const;

  /// As above, warm-started from the last converged solution (q = 0 initially);
  /// the warm start is updated on kOk and kOutOfRange only.
  AnkleStatus forward(const Vec2& theta, Vec2& q_roll_pitch, int* iterations = nullptr);

  /// The warm start used by the non-const forward [rad].
  const Vec2& warmStart() const { return q_warm_; }
  void setWarmStart(const Vec2& q_roll_pitch) { q_warm_ = q_roll_pitch; }

  /// J_a = dq/dθ at the configuration (θ, q) (q from forward(θ)). 2×2, rad/rad.
  /// The constraint Jacobians are evaluated at (θ, q) as given (closure is not
  /// re-checked). kNearSingular when a singularity measure is below
  /// kSingularThreshold: J_a is still written (possibly very large), or zero if
  /// det J_x is exactly zero. kOutsideWorkspace on non-finite input (J_a = 0).
  AnkleStatus jacobian(const Vec2& theta, const Vec2& q_roll_pitch, Mat2& J_a) const;

  /// Actuator torques from ankle torques: τ_θ = J_aᵀ τ_q [N·m].
  static Vec2 actuatorTorque(const Mat2& J_a, const Vec2& tau_q) { return J_a.transpose() * tau_q; }
  /// Ankle torques from actuator torques: τ_q = J_a⁻ᵀ τ_θ [N·m].
  static Vec2 ankleTorque(const Mat2& J_a, const Vec2& tau_theta) { return J_a.transpose().inverse() * tau_theta; }

  /// Loop-closure residuals |B_i − C_i| − l_i [m] (zero on the manifold).
  Vec2 closureResidual(const Vec2& theta, const Vec2& q_roll_pitch) const;

  /// Crank tip B_i and ball joint C_i in the shank frame [m] (for plots and
  /// tests). chain: 0 = a, 1 = b (any other value is treated as b).
  Vec3 crankTip(int chain, double theta) const;
  Vec3 ballPoint(int chain, const Vec2& q_roll_pitch) const;

  /// Limits are inclusive, widened by kRangeTolerance so that FK/IK round-off
  /// at a limit does not flip ok ↔ out_of_range; false for non-finite values.
  bool inAnkleRange(const Vec2& q_roll_pitch) const;
  bool inActuatorRange(const Vec2& theta) const;

  static constexpr int kMaxNewtonIterations = 20;
  static constexpr double kTolerance = 1e-10;         ///< FK step tolerance [rad]
  static constexpr double kMaxStep = 0.5;             ///< FK step limit |Δq|∞ [rad]
  static constexpr double kClosureTolerance = 1e-6;   ///< FK "loop closed" residual [m]
  static constexpr double kRangeTolerance = 1e-9;     ///< slack on the angle limits [rad]
  /// On the dimensionless measures |det J_x|/(|c_a||c_b|) and |J_θ,ii|/r_i
  /// (see the file comment); 1e-3 ≈ a J_a gain ~10³ times the nominal one.
  static constexpr double kSingularThreshold = 1e-3;

 private:
  const AnkleChain& chain(int i) const { return i == 0 ? geometry_.chain_a : geometry_.chain_b; }

  AnkleGeometry geometry_;     // normalized copy (unit u_i, unit e1_i ⊥ u_i)
  Vec3 e2_[2];                 // u_i × e1_i
  double inv_lever_{1.0};      // 1 / (|c_a| |c_b|) [1/m²], scales det J_x
  Vec2 q_warm_{Vec2::Zero()};
};

}  // namespace poise
