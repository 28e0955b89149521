// WholeBodyQp — the 1 kHz whole-body-control QP of Parallel Ankle Kinematics and Momentum Coordination §4.2 (ProxQP dense).
//
// Decision variables  x = [v̇ (nv) ; w_left (6) ; w_right (6)]
//   v̇: generalized acceleration (Pinocchio free-flyer convention);
//   w_k = [f; τ] contact wrench of foot k at its sole frame origin, world axes.
// The joint torques are eliminated: τ = S (M v̇ + h − J_cᵀ w), so every torque
// limit is a linear row in x and the solution gives τ directly.
//
// Cost   Σ_i β_i ‖J_i v̇ + J̇_i v − v̇_i^d‖² + regularization, with the PD law
//        v̇^d = v̇_ref + K_d (v_ref − v) + K_p (x_ref − x)                 (Parallel Ankle Kinematics and Momentum Coordination)
//   tasks: CoM (3), torso orientation (3), swing-foot pose (6 per swing foot),
//   posture (joints: v̇^d = K_p (q_ref − q) + K_d (v_ref − v)), centroidal
//   angular momentum rate (3, target l̇_ref from the balance layer / momentum
//   coordination).
// Equalities (18 rows, fixed):
//   floating-base rows of the dynamics  M_u v̇ + h_u = J_c,uᵀ w      (6)
//   per foot in contact: J_k v̇ + J̇_k v = 0 (contact acceleration)   (6 + 6)
//   per foot not in contact: w_k = 0
// Inequalities (fixed count; rows of an absent contact are left unbounded):
//   per foot, in its contact frame (level_ground_contacts: the ground's normal,
//   world z, with the sole's heading; otherwise the sole's own axes):
//   linearized friction pyramid |f_x|,|f_y| ≤ μ (f_z − friction_force_margin),
//     CoP inside the sole (−heel ≤ cop_x ≤ toe, |cop_y| ≤ half width), yaw
//     torque |τ_z| ≤ μ_z f_z, f_min ≤ f_z ≤ f_max (f_max ramps at contact switches);
//   torque limits per joint, except the parallel ankles: there the two MOTOR
//     limits are enforced, |(J_aᵀ [τ_roll, τ_pitch])_i| ≤ τ_motor,max — a
//     parallelogram in (τ_roll, τ_pitch), not a box on the ankle joints;
//   joint position and velocity limits through acceleration bounds over a
//     look-ahead horizon; the knee non-singularity L_leg ≤ λ·L_leg,max is an
//     exact lower bound on knee flexion (L_leg depends on the knee angle only).
//
// What ProxQP solves: the equalities are eliminated, x = T z + t, with
// nz = nv − 6 free variables (the torque space) and no equality rows. Each
// foot k in contact has J_k = [J_k,base  J_k,leg] with an invertible 6 × 6
// leg block (the knee guard keeps the knee bent), so its leg accelerations
// follow from v̇_base; the base rows then give one contact wrench through the
// invertible J_k,baseᵀ (the base-to-sole twist map). Free variables z:
//   double support: [v̇_base; v̇_upper; w_right]   (w_left, both legs' v̇ dependent)
//   single support: [v̇_base; v̇_upper; v̇_swing leg] (support w and leg dependent)
//   no contact:     [v̇_left leg; v̇_upper; v̇_right leg] (v̇_base from the base rows)
// With foot_tilting, z also holds each foot's pitch acceleration about a sole
// edge, α_k [rad/s²], after its first six entries (nz = nv − 4).
//
// Foot tilting (Active Control of Under-actuated Foot Tilting for Humanoid Push
// Recovery, §II-B): a foot in contact whose WbcReferences::tilt_edge is its toe
// or heel pivots on that edge, a line contact along the sole's y axis a. Its
// edge point does not accelerate and its angular acceleration is α_k a:
//   J_k v̇ + J̇_k v = Ē α_k + ē,   Ē = [d × a; a],   ē = [−ω × (ω × d); 0],
// d the edge point from the sole origin, ω the foot's angular velocity; the
// leg accelerations then follow from v̇_base and α_k. The moment of the contact
// wrench about the edge vanishes (the CoP is on the edge: aᵀτ − (a × d)ᵀf = 0,
// replacing the sole's fore-aft CoP rows), friction, yaw and normal-force rows
// stay. A task of weight w_tilt asks α_k = tilt_acceleration_ref[k], within
// the bounds tilt_acceleration_min/max[k] (the virtual stoppers' limit).
// The reduced cost and C T are formed from the task Jacobians and the block
// structure of T (no dense Tᵀ H T). This requires each contact frame to be
// moved by exactly 6 joints with contiguous indices, disjoint between the feet.
//
// With WbcConfig::solver = jerk the same reduced problem (H, g, C, l, u) is
// solved by gmc::JerkLevelSolver instead of ProxQP: the analytic jerk-level
// solution of "Global Motion Control and Support Base Planning" §III-C, the
// unknown the increment over the previous tick's z, every inequality row a
// penalty potential (a few Newton passes, each one nz × nz LDLT). Only the
// solve differs: the tasks, weights, elimination and torque map are shared.
//
// Model/Data: the constructor sizes the QP once (ProxQP init on first solve);
// solve() is RT-safe (no allocation, no exception) and warm-starts from the
// previous solution. If the solver fails or returns a non-finite result, a
// defined fallback is output (previous torques decayed + joint damping,
// clipped to the limits) and a failure counter is incremented.
#pragma once

#include "poise/common/fields.hpp"
#include "poise/common/types.hpp"
#include "poise/control/gmc/jerk_level_solver.hpp"
#include "poise/dynamics/floating_base_dynamics.hpp"
#include "poise/model/robot_model.hpp"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace poise {

/// How an ankle's two joints are driven.
enum class AnkleKind : int {
  kParallel = 0,  ///< two motors through a closed linkage: τ_motor = J_aᵀ τ_q, limited per motor
  kSerial = 1,    ///< the pitch and roll joints are actuated directly, each within its own torque limit
};
inline field::EnumNames<AnkleKind> fieldEnumNames(AnkleKind) {
  static constexpr field::EnumName<AnkleKind> kNames[] = {{AnkleKind::kParallel, "parallel"}, {AnkleKind::kSerial, "serial"}};
  return {kNames, 2};
}

/// An ankle seen by the WBC: its two serial-equivalent joints and, for a parallel ankle, the motor limit.
struct WbcAnkle {
  std::string roll_joint;            ///< e.g. "left_ankle_roll"
  std::string pitch_joint;           ///< e.g. "left_ankle_pitch"
  double motor_torque_max{60.0};     ///< per motor [N·m] (parallel only)
  AnkleKind kind{AnkleKind::kParallel};

  template <class V>
  static void fields(V& v) {
    v("roll_joint", &WbcAnkle::roll_joint, field::any(), "", "the ankle's roll joint (control-model name)");
    v("pitch_joint", &WbcAnkle::pitch_joint, field::any(), "", "the ankle's pitch joint (control-model name)");
    // checked only for a parallel ankle (WbcConfig::validate)
    v("motor_torque_max", &WbcAnkle::motor_torque_max, field::above(0.0, "> 0"), "N·m", "per motor torque limit (parallel ankles only)");
    v("kind", &WbcAnkle::kind, field::any(), "", "how the two joints are driven: parallel or serial");
  }
};

/// What solves the reduced problem each tick (WbcConfig::solver).
enum class WbcSolver : int {
  kQp = 0,    ///< ProxQP: the limits are hard inequalities
  kJerk = 1,  ///< the analytic jerk-level solution (gmc::JerkLevelSolver): the limits are penalty potentials
};
inline field::EnumNames<WbcSolver> fieldEnumNames(WbcSolver) {
  static constexpr field::EnumName<WbcSolver> kNames[] = {{WbcSolver::kQp, "qp"}, {WbcSolver::kJerk, "jerk"}};
  return {kNames, 2};
}

/// Knee non-singularity: L_leg(knee) ≤ λ (thigh + shank), with
/// L_leg² = l1² + l2² + 2 l1 l2 cos φ and φ = knee + flexion_at_zero (flexion from straight).
struct WbcKneeGuard {
  std::string knee_joint;            ///< e.g. "left_knee"
  double thigh_length{0.36};         ///< hip centre → knee [m]
  double shank_length{0.36};         ///< knee → ankle [m]
  double flexion_at_zero{0.0};       ///< knee flexion at knee angle 0 [rad]

  template <class V>
  static void fields(V& v) {
    v("knee_joint", &WbcKneeGuard::knee_joint, field::any(), "", "the knee joint (control-model name)");
    v("thigh_length", &WbcKneeGuard::thigh_length, field::above(0.0, "> 0"), "m", "hip centre to knee");
    v("shank_length", &WbcKneeGuard::shank_length, field::above(0.0, "> 0"), "m", "knee to ankle");
    v("flexion_at_zero", &WbcKneeGuard::flexion_at_zero, field::any(), "rad", "knee flexion at knee angle 0");
  }
};

/// The sole edge a tilting foot pivots on (WbcReferences::tilt_edge): none (flat), the front or the back edge.
enum class SoleEdge : std::uint8_t { kNone = 0, kToe, kHeel };

/// Sole rectangle around the sole frame origin (x forward, y left) [m].
struct WbcSole {
  double toe{0.14}, heel{0.08}, half_width{0.05};

  template <class V>
  static void fields(V& v) {
    v("toe", &WbcSole::toe, field::positive(), "m", "front edge ahead of the sole frame");
    v("heel", &WbcSole::heel, field::positive(), "m", "back edge behind the sole frame");
    v("half_width", &WbcSole::half_width, field::positive(), "m", "side edges either side of the sole frame");
  }
};

struct WbcConfig {
  // task weights β_i (dimensionless) and PD gains (K_p [1/s²], K_d [1/s])
  double w_com{100.0}, kp_com{100.0}, kd_com{20.0};
  /// The CoM task's vertical row weighs com_height_weight_ratio × w_com: the
  /// CoP bound |τ| ≤ lever · f_z lets the QP buy pitch and roll moment with
  /// vertical force, at the price of the CoM height (a vertical bounce while
  /// walking). ≥ 0.
  double com_height_weight_ratio{1.0};
  double w_torso{30.0}, kp_torso{100.0}, kd_torso{20.0};
  double w_swing{100.0}, kp_swing{400.0}, kd_swing{40.0};
  double w_posture{1.0}, kp_posture{50.0}, kd_posture{10.0};
  double w_angular_momentum{1.0};
  double w_accel_reg{1e-4};          ///< on v̇
  double w_force_reg{1e-5};          ///< on wrenches
  // contact model
  double friction{0.7};              ///< μ of the pyramid (≤ the sole's real friction)
  double torsional_friction{0.02};   ///< μ_z [m]: |τ_z| ≤ μ_z f_z
  double min_normal_force{5.0};      ///< [N] per foot in contact
  /// [N] the friction pyramid counts only the normal force above it,
  /// |f_x|,|f_y| ≤ μ (f_z − margin), in [0, min_normal_force]: a foot the QP
  /// keeps near its minimum load carries a few newtons less in reality, and
  /// friction planned on those newtons is not there (the foot slides).
  double friction_force_margin{5.0};
  double max_normal_force{1500.0};   ///< [N] per foot
  double cop_margin{0.01};           ///< CoP kept this far inside the sole edges [m]
  /// Pose the contact constraints (friction pyramid, CoP box, yaw friction,
  /// normal-force bounds) of each foot in contact in the level ground's frame
  /// (world z normal, the sole's heading) rather than in the sole's frame. The
  /// ground does not tilt with the foot: a foot rolled or pitched by φ onto an
  /// edge still has the ground's friction cone, but in its own frame the cone
  /// and the CoP box lean with it, and a lateral squeeze of the two feet then
  /// reads as extra normal force (f_z,sole ≈ f_z + f_y sin φ) that widens the
  /// CoP and friction bounds, so the QP can squeeze the feet harder and roll
  /// them further onto their edges until they slide.
  /// false: the sole's frame (the sole assumed flat on whatever it stands on).
  bool level_ground_contacts{true};
  WbcSole sole;
  // joint limits through acceleration bounds
  double limit_horizon{0.02};        ///< look-ahead [s] for position/velocity limits
  double max_joint_acceleration{800.0};  ///< [rad/s²], keeps the QP well conditioned
  double knee_lambda{0.97};          ///< λ of the non-singular posture constraint
  // robot-specific parts
  std::string torso_frame{"torso"};
  std::array<WbcAnkle, 2> ankles{};
  std::vector<WbcKneeGuard> knees;
  // solver
  /// ProxQP's iteration budget, outer (proximal/BCL) × inner (semi-smooth
  /// Newton) loops: bounds a tick's worst case. Nominal solves take 1–3 outer
  /// and < 30 inner iterations in all; a problem that needs more is failing
  /// (infeasible or ill-posed) and goes to the relaxed re-solve or the fallback.
  int max_iterations{10};
  int max_inner_iterations{15};
  double eps_abs{1e-6};
  /// A solve that stops unconverged (the iteration limit, or an infeasibility
  /// verdict) with its primal and dual residuals both ≤ this is used, not
  /// discarded: touchdowns can end a solve a little above eps_abs, and the
  /// fallback torques are far worse than such a solution. After a verdict the
  /// residuals need not describe the returned x (a torque row can then be far
  /// outside its bound while the residuals are small), so there every
  /// inequality row must also hold within this × (1 + |bound|). The torques
  /// are clipped to the limits either way. ≥ eps_abs.
  double accept_residual{1e-4};
  double fallback_decay{0.95};       ///< τ ← decay·τ_prev − D v on failure
  double fallback_damping{2.0};      ///< D [N·m·s/rad]
  /// Size the QP for foot tilting (two more variables, α_left and α_right);
  /// false: WbcReferences::tilt_edge is ignored, every contact stays flat.
  bool foot_tilting{false};
  /// weight of the tilt task α_k = tilt_acceleration_ref[k]; a tenth of w_com's default, so that a tilt
  /// law holds its target against the CoM task (at 1 the feet of a pushed robot reached a quarter of it)
  double w_tilt{10.0};
  /// qp: ProxQP with hard limits. jerk: the same tasks and limits, the tasks' cost minimised analytically in the
  /// increment over the previous tick's solution with each limit as a penalty potential ("Global Motion
  /// Control and Support Base Planning" §III-C; gmc::JerkLevelSolver): no inequality solver, the limits hold
  /// only to within their penalty (the torques are clipped to theirs either way).
  WbcSolver solver{WbcSolver::kQp};
  gmc::JerkLevelConfig jerk;  ///< the jerk-level solve's penalty, passes and smoothing (solver: jerk)

  template <class V>
  static void fields(V& v) {
    using field::nonNegative;
    using field::positive;
    using C = WbcConfig;
    v("w_com", &C::w_com, nonNegative(), "", "CoM task weight (x, y rows)");
    v("com_height_weight_ratio", &C::com_height_weight_ratio, nonNegative(), "", "the CoM task's vertical row weighs this × w_com");
    v("kp_com", &C::kp_com, nonNegative(), "1/s²", "CoM task stiffness");
    v("kd_com", &C::kd_com, nonNegative(), "1/s", "CoM task damping");
    v("w_torso", &C::w_torso, nonNegative(), "", "torso orientation task weight");
    v("kp_torso", &C::kp_torso, nonNegative(), "1/s²", "torso task stiffness");
    v("kd_torso", &C::kd_torso, nonNegative(), "1/s", "torso task damping");
    v("w_swing", &C::w_swing, nonNegative(), "", "swing-foot task weight");
    v("kp_swing", &C::kp_swing, nonNegative(), "1/s²", "swing-foot task stiffness");
    v("kd_swing", &C::kd_swing, nonNegative(), "1/s", "swing-foot task damping");
    v("w_posture", &C::w_posture, nonNegative(), "", "posture task weight");
    v("kp_posture", &C::kp_posture, nonNegative(), "1/s²", "posture task stiffness");
    v("kd_posture", &C::kd_posture, nonNegative(), "1/s", "posture task damping");
    v("w_angular_momentum", &C::w_angular_momentum, nonNegative(), "", "centroidal angular-momentum-rate task weight");
    v("w_accel_reg", &C::w_accel_reg, positive(), "", "regularization on v̇");
    v("w_force_reg", &C::w_force_reg, positive(), "", "regularization on the contact wrenches");
    v("friction", &C::friction, positive(), "", "μ of the friction pyramid");
    v("torsional_friction", &C::torsional_friction, nonNegative(), "m", "μ_z: |τ_z| ≤ μ_z f_z");
    v("min_normal_force", &C::min_normal_force, nonNegative(), "N", "per foot in contact");
    v("friction_force_margin", &C::friction_force_margin, nonNegative(), "N",
      "the friction pyramid counts the normal force above it, |f_t| ≤ μ (f_z − margin); ≤ min_normal_force");
    v("max_normal_force", &C::max_normal_force, positive(), "N", "per foot; > min_normal_force");
    v("cop_margin", &C::cop_margin, nonNegative(), "m", "CoP kept this far inside the sole edges; < every sole dimension");
    v("level_ground_contacts", &C::level_ground_contacts, field::any(), "",
      "contact constraints in the level ground's frame (world z normal, sole heading); false: in the sole frame");
    v("sole", &C::sole, field::any(), "", "the sole rectangle (WbcSole)");
    v("limit_horizon", &C::limit_horizon, positive(), "s", "look-ahead of the joint-limit acceleration bounds");
    v("max_joint_acceleration", &C::max_joint_acceleration, positive(), "rad/s²", "joint acceleration bound (QP conditioning)");
    v("knee_lambda", &C::knee_lambda, field::inOpenLow(0.0, 1.0), "", "λ of the knee non-singularity L_leg ≤ λ L_leg,max");
    v("torso_frame", &C::torso_frame, field::any(), "", "frame of the orientation task");
    v("ankles", &C::ankles, field::any(), "", "[left, right] (WbcAnkle)");
    v("knees", &C::knees, field::any(), "", "knee guards (WbcKneeGuard)");
    v("max_iterations", &C::max_iterations, field::atLeast(1.0, ">= 1"), "", "ProxQP outer iteration cap");
    v("max_inner_iterations", &C::max_inner_iterations, field::atLeast(1.0, ">= 1"), "",
      "ProxQP inner (semi-smooth Newton) iteration cap per outer iteration");
    v("eps_abs", &C::eps_abs, positive(), "", "ProxQP absolute tolerance");
    v("accept_residual", &C::accept_residual, field::any(), "",
      "an unconverged solve with primal and dual residuals ≤ this is used; ≥ eps_abs");
    v("fallback_decay", &C::fallback_decay, field::in(0.0, 1.0), "", "τ ← decay·τ_prev − D v on failure");
    v("fallback_damping", &C::fallback_damping, nonNegative(), "N·m·s/rad", "D of the failure fallback");
    v("foot_tilting", &C::foot_tilting, field::any(), "",
      "size the QP for feet that pivot on a sole edge (references' tilt_edge); false: contacts stay flat");
    v("w_tilt", &C::w_tilt, nonNegative(), "", "weight of a tilting foot's pitch-acceleration task");
    v("solver", &C::solver, field::any(), "",
      "what solves each tick: qp (ProxQP, hard limits) or jerk (the analytic jerk-level solution, penalised limits)");
    v("jerk", &C::jerk, field::any(), "", "the jerk-level solve (gmc::JerkLevelConfig; solver: jerk)");
  }

  /// Throws std::invalid_argument naming the field, its value and the valid range.
  void validate() const;
};

/// What the balance layer asks for this tick (world frame unless stated).
struct WbcReferences {
  Vec3 p_com{Vec3::Zero()}, v_com{Vec3::Zero()}, a_com{Vec3::Zero()};
  Mat3 R_torso{Mat3::Identity()};
  Vec3 omega_torso{Vec3::Zero()}, omega_dot_torso{Vec3::Zero()};
  Vec3 l_dot_com{Vec3::Zero()};      ///< reference centroidal angular-momentum rate [N·m]
  VecX q_posture;                    ///< joints (nv − 6); empty → current zero posture
  VecX v_posture;                    ///< joint velocity reference (nv − 6) [rad/s]; empty → zero
  std::array<bool, 2> in_contact{{true, true}};
  std::array<double, 2> normal_force_scale{{1.0, 1.0}};  ///< ramps f_max at contact switches
  // swing feet (used when not in contact): sole-frame pose, twist, acceleration
  std::array<Vec3, 2> p_foot{{Vec3::Zero(), Vec3::Zero()}};
  std::array<Mat3, 2> R_foot{{Mat3::Identity(), Mat3::Identity()}};
  std::array<Vec6, 2> v_foot{{Vec6::Zero(), Vec6::Zero()}};
  std::array<Vec6, 2> a_foot{{Vec6::Zero(), Vec6::Zero()}};
  /// This tick's factors on w_com, w_torso and w_posture, ≥ 0 (a reference
  /// source's phase-dependent stiffness: walking stiffens the CoM and softens
  /// the torso and posture); non-finite or negative → 1.
  double com_weight_scale{1.0};
  double torso_weight_scale{1.0};
  double posture_weight_scale{1.0};
  /// The factor on w_posture for the waist, the joints between the base and
  /// the torso frame, instead of posture_weight_scale, ≥ 0: walking softens the
  /// posture while the waist still holds the pelvis to the torso.
  double waist_posture_weight_scale{1.0};
  /// The same on the angular-momentum task's weight (standing push recovery
  /// lets the upper body go: PushRecoveryMode).
  double angular_momentum_weight_scale{1.0};
  /// One axis of the angular-momentum task held apart (zero: none). With a
  /// unit world axis u here, the task's row about u weighs w_angular_momentum ·
  /// angular_momentum_held_weight_scale with the target l̇_ref,u −
  /// angular_momentum_held_damping · L_u (L the centroidal angular momentum),
  /// the two rows ⊥ u keep w_angular_momentum · angular_momentum_weight_scale
  /// and l̇_ref (push recovery: the roll of a sagittal push is damped while the
  /// rest of the task is let go). Non-unit (|u| ∉ [0.99, 1.01]) → none;
  /// negative or non-finite scale / damping → 1 / 0.
  Vec3 angular_momentum_held_axis{Vec3::Zero()};
  double angular_momentum_held_weight_scale{1.0};
  double angular_momentum_held_damping{0.0};  ///< [1/s]
  /// This tick's factors on the CoM law's gains, world axes (3 × 3): K_p and
  /// K_d become kp_com·S_p and kd_com·S_d (identity: the configured gains). A
  /// reference source's per-axis gains: walking softens the CoM along its
  /// heading (WalkingReferenceConfig::walking_com_kp_scale_sagittal).
  /// Non-finite → identity.
  Mat3 com_kp_scale{Mat3::Identity()};
  Mat3 com_kd_scale{Mat3::Identity()};
  /// Per foot in contact: the sole edge it pivots on (WbcConfig::foot_tilting
  /// only; kNone: flat) and the pitch acceleration about that edge the tilt
  /// task asks [rad/s²] (about the sole's y axis: positive lifts the heel).
  std::array<SoleEdge, 2> tilt_edge{{SoleEdge::kNone, SoleEdge::kNone}};
  std::array<double, 2> tilt_acceleration_ref{{0.0, 0.0}};
  /// Bounds on a tilting foot's pitch acceleration about its edge [rad/s²]
  /// (non-finite: unbounded; lo > hi: both at their mean).
  std::array<double, 2> tilt_acceleration_min{{-1e20, -1e20}};
  std::array<double, 2> tilt_acceleration_max{{1e20, 1e20}};
};

/// The WBC's CoM law: a_des = a_ref + K_d (v_ref − v) + K_p (p_ref − p), world
/// [m/s²], with K_p = kp_com·S_p, K_d = kd_com·S_d (WbcReferences::com_kp_scale,
/// com_kd_scale) (also the feed-forward of momentum coordination). RT-safe.
Vec3 comAccelerationDemand(const WbcConfig& config, const WbcReferences& ref, const Vec3& p_com, const Vec3& v_com);

enum class WbcStatus : std::uint8_t {
  kOk = 0,
  kFallback,        ///< solver failed or non-finite result: fallback torques output
  kNotInitialized,
  /// The QP was infeasible with the joint position/velocity limits; solved
  /// again with those rows relaxed to the acceleration limit ±max_joint_acceleration
  /// (contact, friction, CoP and torque limits kept): torques valid, a joint may
  /// run past the horizon's position/velocity bound.
  kRelaxedLimits,
};
const char* to_string(WbcStatus s);

struct WbcOutput {
  VecX v_dot;                        ///< nv
  VecX tau;                          ///< joint torques (nv − 6), serial-equivalent ankle
  std::array<Vec6, 2> wrench{{Vec6::Zero(), Vec6::Zero()}};  ///< world axes at the sole frames
  std::array<Vec2, 2> ankle_motor_torque{{Vec2::Zero(), Vec2::Zero()}};  ///< J_aᵀ [τ_roll; τ_pitch]
  /// Each tilting foot's pitch acceleration about its edge [rad/s²] (0: flat).
  std::array<double, 2> tilt_acceleration{{0.0, 0.0}};
  WbcStatus status{WbcStatus::kNotInitialized};
  int iterations{0};                 ///< ProxQP's iterations, or the jerk-level solve's Newton passes
  /// solver: jerk only — the limit rows outside their bounds at the solution (their penalties acting) and the
  /// largest excess, in the row's units (N, N·m or rad/s²; before the torques' clipping).
  int limit_violations{0};
  double limit_violation_max{0.0};
  long failures{0};                  ///< total fallbacks since construction
  long relaxed_solves{0};            ///< total kRelaxedLimits solves since construction
  /// Wall time of this tick's phases [µs]: QP assembly and reduction, ProxQP
  /// update (copy, scaling, factorization set-up), ProxQP solve.
  double assemble_us{0.0}, qp_update_us{0.0}, qp_solve_us{0.0};
};

/// The full-space QP (x = [v̇; w_left; w_right]) that WholeBodyQp solves in
/// reduced form: min ½ xᵀHx + gᵀx s.t. A x = b, l ≤ C x ≤ u. C's row families:
/// rows [0, 22) contact (11 per foot), [22, 22 + nj) torque (ankle rows in
/// motor space), [22 + nj, 22 + 2 nj) joint acceleration bounds, with
/// foot_tilting [22 + 2 nj, 24 + 2 nj) the tilt acceleration bounds. A reference
/// for tests and diagnostics: built by WholeBodyQp::assembleFullSpace (allocates).
struct WbcFullSpaceQp {
  MatX H, A, C;
  VecX g, b, l, u;
};

class WholeBodyQp {
 public:
  /// Sizes everything for `model` (frames and joints resolved by name; throws
  /// std::invalid_argument naming the field on unknown names or bad config).
  WholeBodyQp(const RobotModel& model, const WbcConfig& config);
  ~WholeBodyQp();
  WholeBodyQp(WholeBodyQp&&) noexcept;

  const WbcConfig& config() const { return config_; }
  static constexpr int kNumEq = 18;             ///< equalities of the full-space QP (eliminated)
  int numVariables() const { return nx_; }       ///< full-space variables nv + 12
  int numReducedVariables() const { return nz_; }  ///< variables ProxQP sees: nv − 6 (+ 2 with foot_tilting)
  int numInequalities() const { return n_in_; }

  /// One tick. `dyn` must be updated at (q, v); `ankle_jacobian[k]` is the
  /// parallel ankle's J_a (q̇ = J_a θ̇) of foot k at the current crank angles.
  /// RT-safe.
  WbcStatus solve(const FloatingBaseDynamics& dyn, const VecX& q, const VecX& v, const WbcReferences& ref,
                  const std::array<Mat2, 2>& ankle_jacobian, WbcOutput& out);

  /// Lower/upper position limit actually used for each joint (URDF limits
  /// tightened by the knee guard) [rad].
  const VecX& jointLowerBound() const { return q_lo_; }
  const VecX& jointUpperBound() const { return q_hi_; }

  /// Reference / diagnostics, not RT-safe (allocates): the full-space QP of this
  /// tick, as solve() would see it before the elimination of the equalities.
  void assembleFullSpace(const FloatingBaseDynamics& dyn, const VecX& q, const VecX& v, const WbcReferences& ref,
                         const std::array<Mat2, 2>& ankle_jacobian, WbcFullSpaceQp& qp) const;
  /// Reference / diagnostics, not RT-safe: solves `qp` with a fresh ProxQP
  /// dense solver (cold start) to eps_abs; returns false if it did not converge.
  static bool solveFullSpace(const WbcFullSpaceQp& qp, double eps_abs, int max_iterations, VecX& x);

 private:
  struct Impl;
  // solve()'s stages, in order; each RT-safe, writing into the members below.
  /// x = T z + t: the contacts' and the floating base's equalities solved for the dependent rows of x.
  void eliminate(const FloatingBaseDynamics& dyn, const VecX& v, const WbcReferences& ref);
  /// Whether foot k pivots on an edge this tick (in contact, foot_tilting, an edge given).
  bool tilting(const WbcReferences& ref, int k) const;
  /// The references' bounds on foot k's tilt acceleration, sanitized. RT-safe.
  static void tiltBounds(const WbcReferences& ref, int k, double& lo, double& hi);
  /// H, g: the weighted tasks, the posture and the regularization, reduced to z.
  void assembleCost(const FloatingBaseDynamics& dyn, const VecX& q, const VecX& v, const WbcReferences& ref);
  /// C, l, u: friction, CoP, normal force, torque (ankles in motor space) and joint limit rows, reduced to z.
  void assembleConstraints(const FloatingBaseDynamics& dyn, const VecX& q, const VecX& v, const WbcReferences& ref,
                           const std::array<Mat2, 2>& ankle_jacobian);
  /// ProxQP on (H, g, C, l, u), retried once with the joint-limit rows relaxed;
  /// true if a usable solution is in the full-space x; `relaxed` tells whether the retry gave it.
  bool solveWithRetries(const WbcReferences& ref, WbcOutput& out, bool& relaxed);
  /// solver: jerk — the jerk-level solve of (H, g, C, l, u) from the previous tick's solution; true if a finite
  /// solution is in the full-space x.
  bool solveJerkLevel(const WbcReferences& ref, WbcOutput& out);
  /// The full-space x (and each tilting foot's acceleration) from a reduced solution z: x = T z + t.
  bool expandSolution(const VecX& z, const WbcReferences& ref, WbcOutput& out);
  /// v̇, wrenches and joint torques from x; torques clipped to the joint and motor limits.
  void mapToTorques(const FloatingBaseDynamics& dyn, const std::array<Mat2, 2>& ankle_jacobian, WbcOutput& out);
  void fallback(const VecX& v, const std::array<Mat2, 2>& ankle_jacobian, WbcOutput& out);
  /// Joint j's acceleration bounds from its position/velocity limits over the look-ahead horizon. RT-safe.
  void accelerationBounds(int j, const VecX& q, const VecX& v, double& lo, double& hi) const;

  const RobotModel& model_;
  WbcConfig config_;
  int nv_{0}, nj_{0}, nx_{0}, nz_{0}, n_in_{0};
  int na_{0};  // tilt variables in z (2 with foot_tilting), at z[6, 6 + na_)
  std::size_t torso_frame_id_{0};
  std::array<int, 2> ankle_roll_{{0, 0}}, ankle_pitch_{{0, 0}};  // joint indices
  std::array<int, 2> leg_start_{{0, 0}};  // v index of the first of each contact's 6 leg joints
  std::vector<int> upper_;                // v indices of the joints of neither leg
  std::vector<char> waist_joint_;         // per joint: 1 if it moves the torso frame relative to the base
  VecX q_lo_, q_hi_, v_max_, tau_max_;
  // reduced QP data, sized once; row-major as ProxQP's MatRef (no conversion copies)
  RowMatX H_, C_;
  VecX g_, l_, u_;
  Mat6X J_task_;
  VecX tau_prev_;
  long failures_{0};
  long relaxed_solves_{0};
  bool initialized_{false};
  bool restart_solver_{false};  // after a failure: no warm start from a bad iterate
  std::unique_ptr<Impl> impl_;  // the ProxQP solver (keeps proxsuite out of this header)
  std::unique_ptr<gmc::JerkLevelSolver> jerk_;  // solver: jerk only
  VecX z_prev_;                 // the previous solution in this tick's z (solver: jerk)
  VecX limit_scale_;            // each limit row's full-space norm (before the elimination): the jerk-level penalty's unit
  std::array<double, 2> tilt_prev_{{0.0, 0.0}};
};

}  // namespace poise
