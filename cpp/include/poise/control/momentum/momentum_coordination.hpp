// MomentumCoordination — the three-stage momentum coordination of Parallel Ankle Kinematics and Momentum Coordination §3.3.
//
// Frames: world (z up, gravity g = (0, 0, −g)); the virtual foot frame V has
// its origin o at the middle of the soles in contact (the stance sole in single
// support), on the ground, and the feet's mean yaw. Moments are those the
// ground exerts on the robot ("ground on robot"), in N·m.
//
// Stage 1 — ankle torque in the virtual foot frame from the floating-base model.
//   The feed-forward centroidal wrench of the CoM law, w_c^ff = [m a_des; 0]
//   + w_g, minus the gravity-compensation wrench w_g = [−m g; 0], moved from the
//   CoM to o by the adjoint (A_d⁻ᵀ):   τ_v = (c − o) × m a_des
//   (a_des = a_ref + K_d (v_ref − v) + K_p (p_ref − p), the WBC's CoM law).
//   The static moment τ_g = (c − o) × (−m g) is what the feet already carry.
//   Split: the feet (CoP in the support polygon) can give a ground moment about
//   o in [n_lo, n_hi] = CoP box × f_z per horizontal axis; the threshold is
//   τ_th = ratio · [n_lo, n_hi] and
//     τ_v^ankle = clamp(τ_v, τ_th,lo − τ_g, τ_th,hi − τ_g),  τ_v^hip = τ_v − τ_v^ankle.
// Stage 2 — reference centroidal angular-momentum rate. The ground moment
//   about o is n_o = l̇ + (c − o) × f, so with the ankle part at its threshold
//   the rest must come from l̇:
//     l̇_ref,xy = −τ_v^hip − K_l l_xy,   l̇_ref,z = −K_l l_z      (clamped to ±max_rate)
//   i.e. the paper's l̇_ref = τ_ankle − τ_th with its moments taken as the robot's
//   action on the ground; zero (pure momentum damping) while the ankles suffice.
// Stage 3 — the QP over the selected joints' velocities ẋ_a (hips, waist, arms):
//     min ½ δ_mᵀ Q_m δ_m + ½ δ_nᵀ Q_n δ_n   s.t.  ẋ_a,min ≤ ẋ_a ≤ ẋ_a,max
//     δ_m = A_a ẋ_a + A_u ẋ_u − l_ref,   δ_n = ẋ_a − ẋ_a^ref
//   A_a, A_u: angular rows of the centroidal momentum matrix A_G for the selected
//   and the other coordinates (ẋ_u: their current velocities, left unchanged);
//   l_ref = l + T_h l̇_ref (the momentum the reference rate reaches within the
//   horizon T_h). Q_m = q_m I₃, Q_n = q_n I. Its solution is the posture task's
//   velocity reference of the selected joints in the WBC. The unconstrained
//   minimizer (one n × n Cholesky solve, boxQpInteriorSolution) is the QP's
//   exact solution when it lies inside the bounds (standing: almost every
//   tick); otherwise ProxQP solves the box QP.
//
// Model/Data: the constructor resolves joint names and sizes the stage-3 QP
// (ProxQP dense, box rows); update() is RT-safe (no allocation, no exception).
#pragma once

#include "poise/common/types.hpp"
#include "poise/control/wbc/whole_body_qp.hpp"
#include "poise/dynamics/floating_base_dynamics.hpp"
#include "poise/model/robot_model.hpp"

#include <memory>

#include "poise/common/fields.hpp"
#include <string>
#include <vector>

namespace poise {

struct MomentumCoordinationConfig {
  bool enabled{true};                    ///< off: l̇_ref = −K_l·l and no stage 3 (the comparison baseline)
  double threshold_ratio{0.7};           ///< τ_th as a fraction of the support polygon's moment range, (0, 1]
  double momentum_damping{5.0};          ///< K_l [1/s]
  /// |l̇_ref| bound per axis [N·m]. The hips can give a transient only: a larger
  /// bound spends their range early and does not recover larger pushes.
  double max_rate{15.0};
  double horizon{0.1};                   ///< T_h [s]: l_ref = l + T_h l̇_ref
  double q_momentum{1.0};                ///< q_m: weight of δ_m [1/(kg·m²/s)²]
  double q_posture{0.02};                ///< q_n: weight of δ_n = ẋ_a − the posture's velocity reference [1/(rad/s)²]
  double velocity_limit_fraction{0.5};   ///< |ẋ_a| ≤ fraction × the joint's velocity limit, (0, 1]
  /// The WBC's angular-momentum task weight while enabled. Weights ≥ 5 let the
  /// l̇ task win over the CoM height (the hip swing lowers the CoM).
  double wbc_angular_momentum_weight{1.0};
  std::vector<std::string> joints;       ///< stage-3 joints (control-model names); empty → stage 3 off

  template <class V>
  static void fields(V& v) {
    using C = MomentumCoordinationConfig;
    v("enabled", &C::enabled, field::any(), "", "off: l̇_ref = −K_l·l and no stage 3");
    v("threshold_ratio", &C::threshold_ratio, field::inOpenLow(0.0, 1.0), "",
      "τ_th as a fraction of the support polygon's moment range");
    v("momentum_damping", &C::momentum_damping, field::nonNegative("a finite value >= 0 [1/s]"), "1/s", "K_l");
    v("max_rate", &C::max_rate, field::positive("a finite value > 0 [N·m]"), "N·m", "|l̇_ref| bound per axis");
    v("horizon", &C::horizon, field::inOpenLow(0.0, 1.0, "in (0, 1] s"), "s", "T_h: l_ref = l + T_h l̇_ref");
    v("q_momentum", &C::q_momentum, field::positive(), "1/(kg·m²/s)²", "q_m, weight of the momentum error δ_m");
    v("q_posture", &C::q_posture, field::positive("a finite value > 0 (keeps the stage-3 QP strictly convex)"),
      "1/(rad/s)²", "q_n, weight of the joint velocities' departure from the posture reference");
    v("velocity_limit_fraction", &C::velocity_limit_fraction, field::inOpenLow(0.0, 1.0), "",
      "|ẋ_a| ≤ fraction × the joint's velocity limit");
    v("wbc_angular_momentum_weight", &C::wbc_angular_momentum_weight, field::nonNegative(), "",
      "the WBC's angular-momentum task weight while enabled");
    v("joints", &C::joints, field::any(), "", "stage-3 joints (control-model names); empty: stage 3 off");
  }

  /// Throws std::invalid_argument naming the field, its value and the valid range.
  void validate() const;
};

/// Everything a tick computed (logged; read after update()).
struct MomentumCoordinationState {
  Vec3 p_virtual_foot{Vec3::Zero()};     ///< o [m], world
  Vec2 tau_v{Vec2::Zero()};              ///< stage 1: dynamic ankle torque at o, V axes (x, y) [N·m]
  Vec2 tau_static{Vec2::Zero()};         ///< τ_g, V axes [N·m]
  Vec2 tau_ankle{Vec2::Zero()};          ///< τ_v^ankle [N·m]
  Vec2 tau_hip{Vec2::Zero()};            ///< τ_v^hip [N·m]
  Vec2 threshold_lo{Vec2::Zero()}, threshold_hi{Vec2::Zero()};  ///< τ_th per axis [N·m]
  Vec3 l_dot_ref{Vec3::Zero()};          ///< stage 2, world [N·m]
  Vec3 l_ref{Vec3::Zero()};              ///< [kg·m²/s], world
  VecX joint_velocity;                   ///< stage 3: ẋ_a (selected joints, config order) [rad/s]
  bool hip_strategy{false};              ///< the ankle part saturated this tick
  bool qp_ok{false};                     ///< stage 3 solved (false: ẋ_a = its reference)
  long qp_failures{0};
};

/// The unconstrained minimizer x* = −H⁻¹ g of the strictly convex
/// ½ xᵀHx + gᵀx (H symmetric positive definite, n × n), by a Cholesky
/// factorization in place: `H` holds H on entry and its factor on return.
/// Returns true if x* is finite and lies in the box lo ≤ x ≤ hi: then it is
/// the box QP's exact solution (the KKT conditions hold with zero
/// multipliers). Otherwise (or if H is not positive definite) it returns
/// false: a bound is active at the box QP's solution, which needs a QP
/// solver. `x` must have n entries. RT-safe (no allocation).
bool boxQpInteriorSolution(MatX& H, const VecX& g, const VecX& lo, const VecX& hi, VecX& x);

class MomentumCoordination {
 public:
  /// Throws std::invalid_argument (naming the field) on bad config or unknown joints.
  MomentumCoordination(const RobotModel& model, const MomentumCoordinationConfig& config, const WbcConfig& wbc);
  ~MomentumCoordination();
  MomentumCoordination(MomentumCoordination&&) noexcept;

  const MomentumCoordinationConfig& config() const { return config_; }
  int numSelectedJoints() const { return static_cast<int>(selected_.size()); }
  /// Control-model joint index of each selected joint (config order).
  const std::vector<int>& selectedJoints() const { return selected_; }

  /// Stages 1–3 for this tick. `dyn` updated at (q, v). Writes ref.l_dot_com
  /// and, when stage 3 runs, ref.v_posture of the selected joints (the other
  /// entries are left as they are; v_posture is sized nv − 6 if empty). RT-safe.
  void update(const FloatingBaseDynamics& dyn, const VecX& v, WbcReferences& ref);
  /// Stage 3 only, toward a rate another law chose (Global Motion Control's τ): ref.l_dot_com = l_dot_ref
  /// [N·m, world] as given (no ±max_rate bound), l_ref = l + T_h l̇_ref, and with enabled its joints carry
  /// it. Stages 1–2 are not run (their state reads zero). RT-safe.
  void follow(const FloatingBaseDynamics& dyn, const VecX& v, WbcReferences& ref, const Vec3& l_dot_ref);

  const MomentumCoordinationState& state() const { return state_; }

 private:
  struct Qp;
  void distribute(const FloatingBaseDynamics& dyn, const VecX& v, WbcReferences& ref);  // stage 3
  const RobotModel& model_;
  MomentumCoordinationConfig config_;
  WbcConfig wbc_;
  std::vector<int> selected_;      // joint indices
  std::vector<char> is_selected_;  // per velocity coordinate (nv)
  Mat3X A_sel_;                    // 3 × n_a
  VecX v_ref_sel_;                 // ẋ_a^ref
  MomentumCoordinationState state_;
  std::unique_ptr<Qp> qp_;
};

}  // namespace poise
