// LipmMpc — the footstep MPC on the linear inverted pendulum of Parallel Ankle Kinematics and Momentum Coordination §4.1.
//
// Model. Per horizontal axis (world x and y), with the CoM at constant height
// z_com and ω = √(g / z_com) [1/s]:
//     c̈ = ω² (c − p)            c: CoM [m], p: ZMP [m]
// The ZMP is held constant over a step (zero-order hold, p = the stance foot's
// centre; no double support in this model), which makes the discretization
// over a duration t exact:
//     x(t) = A(t) x(0) + B(t) p,   x = (c, ċ)
//     A(t) = [[cosh ωt, sinh ωt / ω], [ω sinh ωt, cosh ωt]],   B(t) = [1 − cosh ωt, −ω sinh ωt]ᵀ
// lipmInStep() is the same solution evaluated inside a step: the 1 kHz CoM
// reference between MPC updates.
//
// Horizon. The solve happens at any time inside the current step. The current
// stance foot p_0 is fixed (it is on the ground) and holds the ZMP for the
// time τ still left in the step; the decisions are the N next footsteps
// p_1 … p_N (x and y: 2N variables), each the ZMP for one full step T_s:
//     x_1 = A(τ) x_0 + B(τ) p_0,   x_{k+1} = A(T_s) x_k + B(T_s) p_k   (k = 1 … N)
// Cost (the Parallel Ankle Kinematics and Momentum Coordination paper's, per axis, summed over x and y):
//     Σ_{k=1..N} Q (v_k − v_ref,k)² + R (p_k − p_ref,k)²
// where v_k is the CoM velocity of step k. Choice (VelocityCost): by default
// v_k is the step's mean velocity (c_{k+1} − c_k) / T_s. The paper's ċ sampled
// at the step boundary is the gait's peak speed, not its speed: tracking it
// walks ~13 % slower than commanded at T_s = 0.4 s (the periodic gait has
// ċ_boundary / mean = (ωT/2) coth(ωT/2) = 1.15), and laterally it fights the
// sway the alternating feet need (its boundary velocity is not zero).
// With the mean velocity, the nominal footsteps below are the cost's zero on
// the periodic orbit, which therefore walks at exactly the command.
// VelocityCost::kBoundary keeps the paper's literal reading.
//
// Nominal footsteps p_ref (the R term; also the fallback plan). Headings
// θ_k = θ_0 + k ω_z T_s (θ_0: the stance foot's yaw, ω_z: the yaw-rate
// command); sides s_k = +1 left / −1 right, alternating from the stance foot;
// n(θ) = (−sin θ, cos θ) the lateral axis, w the step width. The gait centre
// moves by T_s R(θ_{k−1} + ω_z T_s / 2) v_cmd per step and foot k sits at
// centre_k + s_k (w/2) n(θ_k). Anchoring (choice): the first nominal foot is
// placed where the periodic gait at v_cmd has it relative to the DCM at the
// end of the current step, p_ref,1 = ξ_1 − R(θ_1) b with
//     b = ( (v_x T/2)(coth(ωT/2) − 1),  (v_y T/2)(coth(ωT/2) − 1) − s_1 (w/2)(1 − tanh(ωT/2)) ),
// not at p_0 + one nominal step: anchored at the stance foot, a phase error
// between the CoM and the feet costs nothing to keep and decays only slowly
// (a step-length oscillation for many steps after a start from rest);
// anchored at the DCM the reference itself corrects it. On the
// periodic orbit both anchorings give the same footsteps. The velocity
// reference of step k is R(θ_k) v_cmd.
// Constraint tightening (choice): steps 2 … N are planned within σ_p L_max
// (planned_step_fraction, 0.9); only the next step may use the full L_max.
// A plan that needs L_max in the future is one disturbance away from
// infeasible (a few mm/s of velocity noise suffice at a start from rest);
// the (1 − σ_p) L_max kept back is what the next step
// uses to catch a disturbance.
// Command saturation (choice): the command is saturated to a fraction σ
// (command_saturation, 0.8: 0.5 m/s with the defaults) of the fastest
// periodic gait the bounds allow (saturateWalkCommand, walk_command.hpp: the
// one rule, shared with the command's callers): straight ahead
// |v_x| ≤ σ L_max / T_s and |v_y| ≤ σ min(w − w_min, w_max − w) / T_s, the
// yaw rate |ω_z| ≤ σ θ_max / T_s, and turning narrows both (the turning gait's
// steps must fit the same bounds).
// Tracking an unreachable speed (or the gait exactly at L_max, which is only
// marginally capturable) makes the optimum accelerate the CoM to the edge of
// capturability by the end of the horizon; the DCM then outruns every
// reachable footstep and the next QPs are (numerically) infeasible.
//
// Kinematic reachability (linear, 2 rows per step): the displacement
// p_k − p_{k−1} in the frame of foot k−1 (heading θ_{k−1}) has a forward
// component in [−L_max, L_max] (±σ_p L_max for k ≥ 2, above) and a lateral
// component s_k·Δy in [w_min, w_max] (the swing foot lands on its own side).
//
// Defaults: the Parallel Ankle Kinematics and Momentum Coordination paper's table (g 9.81, z_com 0.85, N 10, T_s 0.4 s, Q 1.0,
// R 0.1) except the max step length: the table's d = 0.15 m allows at most
// 0.15 / 0.4 = 0.375 m/s, below the paper's own 0.48 m/s walk (a known
// inconsistency of the seed). We keep T_s and ship L_max = 0.25 m: 0.48 m/s
// needs 0.192 m steps, and the 30 % margin lets the MPC accelerate and catch
// a disturbance. The step width w = 0.18 m is a stance with the hips ±0.09 m;
// [w_min, w_max] = [0.12, 0.36] m keeps the 0.10 m-wide soles apart. With
// σ = 0.8 the fastest reference is 0.8 × 0.25 / 0.4 = 0.5 m/s ≥ 0.48 m/s.
//
// Decision variables (conditioning): the QP does not optimize the footsteps
// directly but the divergent component of motion ξ = c + ċ/ω at the end of
// each planned step, d_k = ξ_{k+1}; the footstep follows as
// p_k = (E ξ_k − ξ_{k+1}) / (E − 1), E = e^{ωT_s}. It is the same QP under a
// linear change of variables, but in footstep coordinates a step's effect on
// the later CoM velocities grows as E^k (E ≈ 3.9 here, E^10 ≈ 8·10⁵: a Hessian
// conditioned ~10¹³); in DCM coordinates every map is O(1).
//
// QP: 2N variables, 2N inequality rows, no equalities, dense ProxQP sized and
// initialized once in the constructor (the Hessian is constant: it depends on
// ω, T_s, Q, R, N only), warm-started from the previous solution (shifted by
// one step when the stance foot changed), posed about the stance foot (its
// data stay O(1) however far the robot walks), duality gap checked (residuals
// alone accept a shifted warm start whose multipliers sit on rows no longer
// active). solve() is RT-safe: no allocation (ProxQP through
// poise/common/proxqp_dense.hpp), no exception, never a NaN in the
// plan (a failed solve returns the nominal footsteps projected onto the
// reachable set, with a status).
#pragma once

#include "poise/common/fields.hpp"
#include "poise/common/types.hpp"
#include "poise/planning/walk_command.hpp"

#include <memory>

namespace poise {

/// The LIPM's natural frequency ω = √(g / z_com) [1/s]. g [m/s²], z_com [m] > 0.
double lipmOmega(double gravity, double z_com);

/// State-transition matrix A(t) of x = (c, ċ) over t [s] with the ZMP held (RT-safe).
Mat2 lipmA(double omega, double t);

/// Input vector B(t) [(m, m/s) per m of ZMP] over t [s] with the ZMP held (RT-safe).
Vec2 lipmB(double omega, double t);

/// One axis of the analytic solution inside a step: the state (c [m], ċ [m/s])
/// at time t ∈ [0, T] [s] after a state x0 = (c, ċ), with the ZMP held at
/// p_zmp [m]. Equal to A(t) x0 + B(t) p_zmp. RT-safe.
Vec2 lipmInStep(double omega, const Vec2& x0, double p_zmp, double t);

enum class FootSide : int { kLeft = 1, kRight = -1 };  ///< the sign s of the lateral offset

/// Which CoM velocity the Q term tracks (see the header comment).
enum class VelocityCost : int {
  kStepAverage = 0,  ///< (c_{k+1} − c_k) / T_s: the walking speed (default)
  kBoundary = 1,     ///< ċ at the end of step k: the seed's literal reading
};
inline field::EnumNames<VelocityCost> fieldEnumNames(VelocityCost) {
  static constexpr field::EnumName<VelocityCost> kNames[] = {{VelocityCost::kStepAverage, "step_average"},
                                                             {VelocityCost::kBoundary, "boundary"}};
  return {kNames, 2};
}

struct LipmMpcConfig {
  double gravity{9.81};          ///< g [m/s²], > 0
  double z_com{0.85};            ///< constant CoM height [m], (0, 5]
  int horizon_steps{10};         ///< N, [1, 50]
  double step_duration{0.4};     ///< T_s [s], (0, 5]
  double q_velocity{1.0};        ///< Q [1/(m/s)²], > 0 (conditions the QP in DCM coordinates)
  double r_zmp{0.1};             ///< R [1/m²], > 0 (keeps the QP strictly convex)
  /// L_max [m]: |forward step| bound, in the previous foot's frame, > 0. The
  /// seed's 0.15 m cannot reach its 0.48 m/s (see the header comment).
  double max_step_length{0.25};
  double step_width{0.18};       ///< w [m]: nominal lateral distance between the feet, in [w_min, w_max]
  double min_step_width{0.12};   ///< w_min [m], > 0
  double max_step_width{0.36};   ///< w_max [m], > w_min
  VelocityCost velocity_cost{VelocityCost::kStepAverage};
  /// σ_p: steps 2 … N are planned within σ_p L_max (the first keeps L_max), (0, 1]
  double planned_step_fraction{0.9};
  /// σ: the references use at most σ × the fastest speed L_max (and the widths) allow,
  /// (0, planned_step_fraction): the reach between them is what a change of command
  /// uses (the walking command's rate limit, walk_command.hpp)
  double command_saturation{0.8};
  /// θ_max [rad]: the largest heading change of a footstep from the previous
  /// foot, (0, π/2]. The yaw-rate command saturates at σ θ_max / T_s. The
  /// default is a generic hip-yaw range; a robot sets its own
  /// (poise.sim.walk.mpc_config: one hip's yaw range).
  double max_step_yaw{0.5};
  bool warm_start{true};         ///< start ProxQP from the previous solution
  double qp_eps_abs{1e-9};       ///< ProxQP absolute tolerance, (0, 1e-2]
  int qp_max_iter{200};          ///< ProxQP iteration limit, ≥ 1

  template <class V>
  static void fields(V& v) {
    using C = LipmMpcConfig;
    v("gravity", &C::gravity, field::positive("a finite value > 0 [m/s²]"), "m/s²", "g");
    v("z_com", &C::z_com, field::inOpenLow(0.0, 5.0, "in (0, 5] m"), "m", "the constant CoM height");
    v("horizon_steps", &C::horizon_steps, field::in(1, 50, "an integer in [1, 50]"), "", "N, steps planned");
    v("step_duration", &C::step_duration, field::inOpenLow(0.0, 5.0, "in (0, 5] s"), "s", "T_s");
    v("q_velocity", &C::q_velocity, field::positive("a finite value > 0 (the velocity term conditions the QP)"),
      "1/(m/s)²", "Q, CoM velocity tracking weight");
    v("r_zmp", &C::r_zmp, field::positive("a finite value > 0 (keeps the QP strictly convex)"), "1/m²",
      "R, footstep (ZMP) reference weight");
    v("max_step_length", &C::max_step_length, field::positive("a finite value > 0 [m]"), "m",
      "L_max, |forward step| in the previous foot's frame");
    v("step_width", &C::step_width, field::any(), "m",
      "w, nominal lateral distance between the feet, in [min_step_width, max_step_width]");
    v("min_step_width", &C::min_step_width, field::positive("a finite value > 0 [m]"), "m", "w_min");
    v("max_step_width", &C::max_step_width, field::any(), "m", "w_max, > min_step_width");
    v("velocity_cost", &C::velocity_cost, field::any(), "", "which CoM velocity the Q term tracks");
    v("planned_step_fraction", &C::planned_step_fraction, field::inOpenLow(0.0, 1.0), "",
      "σ_p: steps 2 … N are planned within σ_p L_max");
    v("command_saturation", &C::command_saturation, field::any(), "",
      "σ: the references use at most σ × the fastest speed the step bounds allow, in (0, planned_step_fraction)");
    v("max_step_yaw", &C::max_step_yaw, field::inOpenLow(0.0, 0.5 * 3.14159265358979323846, "in (0, pi/2] rad"), "rad",
      "θ_max, the largest heading change of a footstep from the previous foot");
    v("warm_start", &C::warm_start, field::any(), "", "start ProxQP from the previous solution");
    v("qp_eps_abs", &C::qp_eps_abs, field::inOpenLow(0.0, 1e-2, "in (0, 1e-2]"), "", "ProxQP absolute tolerance");
    v("qp_max_iter", &C::qp_max_iter, field::atLeast(1, "an integer >= 1"), "", "ProxQP iteration limit");
  }

  /// Throws std::invalid_argument naming the field, its value and the valid range.
  void validate() const;
};

/// What one solve() reads. World frame (z up), SI units.
struct LipmMpcInput {
  Vec2 c_com_world{Vec2::Zero()};          ///< CoM horizontal position [m]
  Vec2 v_com_world{Vec2::Zero()};          ///< CoM horizontal velocity [m/s]
  Vec2 p_stance_world{Vec2::Zero()};       ///< centre of the current stance foot (the ZMP now) [m]
  double stance_yaw{0.0};                  ///< the stance foot's heading θ_0 [rad]
  FootSide stance_side{FootSide::kRight};  ///< which foot is on the ground
  double time_remaining{0.4};              ///< τ: time left in the current step [s], clamped to [0, T_s]
  Vec2 v_cmd_heading{Vec2::Zero()};        ///< commanded (forward, lateral) velocity in the heading frame [m/s]
  double yaw_rate_cmd{0.0};                ///< ω_z [rad/s]: rotates the nominal footsteps
};

enum class LipmMpcStatus : int {
  kSolved = 0,        ///< the QP converged: the plan is its optimum
  kNotConverged = 1,  ///< ProxQP stopped (iteration limit, infeasible): plan = projected nominal footsteps
  kInvalidInput = 2,  ///< a non-finite input: the previous plan is kept unchanged
};

/// The MPC's output, sized once (N) in the LipmMpc constructor. World frame.
struct LipmPlan {
  LipmMpcStatus status{LipmMpcStatus::kInvalidInput};
  int qp_iterations{0};                       ///< ProxQP's iteration count of this solve
  int qp_status{-1};                          ///< ProxQP's QPSolverOutput (0 solved; diagnostics), −1 not run
  double omega{0.0};                          ///< ω [1/s] (for sample())
  double step_duration{0.0};                  ///< T_s [s]
  double time_remaining{0.0};                 ///< τ used [s]
  Vec2 c_com_world{Vec2::Zero()};             ///< the CoM state the plan starts from [m]
  Vec2 v_com_world{Vec2::Zero()};             ///< [m/s]
  Vec2 p_stance_world{Vec2::Zero()};          ///< p_0 [m]
  FootSide stance_side{FootSide::kRight};
  Vec2 v_cmd_heading{Vec2::Zero()};           ///< the command the references used (saturated) [m/s]
  double yaw_rate_cmd{0.0};                   ///< the yaw rate they used (saturated) [rad/s]
  Eigen::Matrix<double, Eigen::Dynamic, 2> footsteps_world;  ///< N × 2: p_1 … p_N [m]
  Eigen::Matrix<double, Eigen::Dynamic, 2> nominal_world;    ///< N × 2: p_ref,1 … p_ref,N [m]
  VecX footstep_yaw;                          ///< N: θ_1 … θ_N [rad] (nominal headings)
  Eigen::VectorXi footstep_side;              ///< N: s_1 … s_N (+1 left, −1 right)
  /// (N + 1) × 2: CoM position at the step boundaries, row 0 at the end of the
  /// current step (after τ), row k at the end of step k [m].
  Eigen::Matrix<double, Eigen::Dynamic, 2> com_position_world;
  Eigen::Matrix<double, Eigen::Dynamic, 2> com_velocity_world;  ///< (N + 1) × 2 [m/s], same rows

  /// The plan's reference at time t [s] after the solve: CoM position [m] and
  /// velocity [m/s] and the ZMP [m] (the foot in stance then), from the exact
  /// in-step solution. t is clamped to [0, τ + N T_s]. RT-safe.
  void sample(double t, Vec2& c_com_world_out, Vec2& v_com_world_out, Vec2& p_zmp_world_out) const;
  /// Sizes (and zeroes) the arrays for a horizon of N steps. Allocates; not RT-safe.
  void resize(int num_steps);
  /// True if the arrays are sized for N steps. RT-safe.
  bool sizedFor(int num_steps) const noexcept;
};

class LipmMpc {
 public:
  /// Validates the config (throws std::invalid_argument naming the field),
  /// sizes and initializes the QP and the plan. Allocates; not RT-safe.
  explicit LipmMpc(const LipmMpcConfig& config);
  ~LipmMpc();
  LipmMpc(LipmMpc&&) noexcept;
  LipmMpc& operator=(LipmMpc&&) noexcept;

  const LipmMpcConfig& config() const { return config_; }
  double omega() const { return omega_; }
  int numVariables() const { return 2 * config_.horizon_steps; }
  int numInequalities() const { return 2 * config_.horizon_steps; }

  /// One MPC update: writes plan() and returns its status. RT-safe (no
  /// allocation, no exception); the plan is finite whatever the status.
  LipmMpcStatus solve(const LipmMpcInput& input);

  const LipmPlan& plan() const { return plan_; }

 private:
  struct Qp;
  void buildNominal(const LipmMpcInput& in);
  void buildConstraints(const LipmMpcInput& in);
  void projectNominal(const LipmMpcInput& in);
  void predictCom(bool from_solution);
  void shiftWarmStart();

  LipmMpcConfig config_;
  WalkCommandLimits limits_;    // the command's reachable set (saturateWalkCommand)
  double omega_{0.0};
  double growth_{1.0};          // E = e^{ωT_s}: the DCM's growth over a step
  // Per-axis condensed maps over the decisions d (N) and s_1 = (ξ_1, ζ_1):
  //   tracked velocities v = G_v d + F_v s_1,  footsteps p = M d + F_p s_1
  MatX G_v_, F_v_, M_, F_p_;
  MatX v_ref_;                  // N × 2 world [m/s]
  VecX residual_;               // N scratch
  Vec2 xi_1_{Vec2::Zero()};     // ξ_1 = c + ċ/ω at the end of the current step, per axis [m]
  Vec2 zeta_1_{Vec2::Zero()};   // ζ_1 = c − ċ/ω [m]
  LipmPlan plan_;
  bool has_previous_{false};
  FootSide previous_side_{FootSide::kRight};
  Vec2 previous_origin_{Vec2::Zero()};  // the stance foot the previous QP was posed about
  std::unique_ptr<Qp> qp_;
};

}  // namespace poise
