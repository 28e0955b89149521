// Walking-command saturation — the one rule that turns any velocity command
// (forward, lateral [m/s] in the heading frame, yaw rate [rad/s]) into one the
// robot can walk: the LipmMpc's references, the Python MpcScheduler and the
// real-time command channel all go through it. A command beyond reach walks
// at the nearest reachable command, reached at a bounded rate; a non-finite
// command is zero (stand still) with a status.
//
// Reach (the MPC's periodic gait, see lipm_mpc.hpp). At a constant command
// v = (v_x, v_y) and yaw rate ω_z each step turns by φ = ω_z T_s, and step k's
// displacement in the frame of foot k−1 (side s_k = ±1, width w) is
//     forward  T u_f − s_k (w/2) sin φ
//     lateral  s_k T u_l + (w/2)(1 + cos φ)   (toward the swing foot's side)
// with u = (u_f, u_l) = R(φ/2) v (the gait centre moves along the mean heading
// of the two feet). Every step of that gait, either side, must lie within σ
// (LipmMpcConfig::command_saturation) of the MPC's reachability bounds:
//     T |u_f| + (w/2)|sin φ|                 ≤ σ L_max
//     (w/2)(1 + cos φ) − T |u_l|             ≥ w − σ (w − w_min)
//     (w/2)(1 + cos φ) + T |u_l|             ≤ w + σ (w_max − w)
//     |φ|                                    ≤ σ θ_max   (max_step_yaw)
// At φ = 0 these are the MPC's |v_x| ≤ σ L_max / T_s and
// |v_y| ≤ σ min(w − w_min, w_max − w) / T_s. The yaw rate is clamped first
// (turning keeps priority), then u is clamped to its box (for a fixed φ the
// reachable set of u is that box, so the clamp is the Euclidean projection:
// the nearest reachable command). The yaw limit is lowered at construction
// until the box is non-empty (a turn that leaves no width between the feet
// is not reachable).
//
// Rate of change. From the periodic gait at v₁, the DCM's offset from the
// stance foot at the ZMP switch is b(v) = v T / (E − 1), E = e^{ω T_s}; the
// one step that moves the gait to v₂ is Δ = v₁ T + (v₁ − v₂) T / (E − 1)
// (longer when slowing down). From the fastest reachable gait (σ L_max) that
// step fits the bound the MPC plans its later steps within (σ_p L_max,
// planned_step_fraction) for |v₁ − v₂| ≤ (σ_p − σ) L_max (E − 1) / T per step:
//     forward acceleration  a_f = (σ_p − σ) L_max (E − 1) / T_s²
//     lateral acceleration  a_l = (1 − σ) min(w − w_min, w_max − w) (E − 1) / T_s²
// (laterally the MPC plans every step within the full bounds), and the yaw
// rate may change by its own limit per step, α = ω_max / T_s (a reversal
// takes two steps). A stop from the fastest gait takes
// v_max / a_f = σ T / ((σ_p − σ)(E − 1)) (1.1 s with the defaults).
// The start from rest is the same ramp: the gait initiation aims at the
// command one step of acceleration from rest (WalkCommandLimiter::start()).
//
// RT: saturate() and the limiter's update() / start() / reset() do not
// allocate, throw or fail; the construction and validate() throw
// std::invalid_argument naming the field, its value and the valid range.
#pragma once

#include <cstdint>

namespace poise {

struct LipmMpcConfig;  // lipm_mpc.hpp (which includes this header: LipmMpc saturates with it)

/// A walking command in the heading frame: forward, lateral [m/s] (left > 0), yaw rate [rad/s] (left > 0).
struct WalkCommand {
  double forward{0.0};
  double lateral{0.0};
  double yaw_rate{0.0};
};

/// What saturate() / the limiter did to a command: a bit set (0: passed unchanged).
enum WalkCommandStatus : std::uint32_t {
  kWalkCommandOk = 0,
  kWalkCommandSaturated = 1u << 0,    ///< beyond reach: the nearest reachable command
  kWalkCommandRateLimited = 1u << 1,  ///< the applied command is still on its way to the target
  kWalkCommandInvalid = 1u << 2,      ///< a non-finite component: zero (stand still) was used
};

/// The reachable command set and its rates, derived from the MPC's
/// configuration (its step limits and timing, lipm_mpc.hpp). Plain data:
/// a caller may lower the rates (validate() checks). The defaults are
/// fromMpcConfig(LipmMpcConfig{}), rounded.
struct WalkCommandLimits {
  double step_duration{0.4};        ///< T_s [s], > 0
  double step_width{0.18};          ///< w [m], > 0: the nominal distance between the feet
  double forward_reach{0.2};        ///< σ L_max [m]: the forward step a periodic gait may use, > 0
  double inward_reach{0.048};       ///< σ (w − w_min) [m]: how much narrower than w a periodic step may be, [0, w)
  double outward_reach{0.144};      ///< σ (w_max − w) [m]: how much wider, ≥ 0
  double max_forward_speed{0.5};    ///< σ L_max / T_s [m/s] (also backward), > 0
  double max_lateral_speed{0.12};   ///< σ min(w − w_min, w_max − w) / T_s [m/s], ≥ 0
  double max_yaw_rate{1.0};         ///< [rad/s], ≥ 0: σ θ_max / T_s, or less if the box empties first
  double max_forward_acceleration{0.45};  ///< a_f [m/s²], > 0
  double max_lateral_acceleration{0.22};  ///< a_l [m/s²], > 0 (or 0 if max_lateral_speed is 0)
  double max_yaw_acceleration{2.5};       ///< α [rad/s²], > 0 (or 0 if max_yaw_rate is 0)

  /// The limits of the header comment for `mpc` (validated first). Throws
  /// std::invalid_argument naming the field if the MPC's configuration leaves
  /// no room to change speed (planned_step_fraction ≤ command_saturation).
  static WalkCommandLimits fromMpcConfig(const LipmMpcConfig& mpc);
  /// Throws std::invalid_argument "WalkCommandLimits.<field> = <value>: expected <range>".
  void validate() const;

  /// The reachable box of u = R(φ/2) v at a step yaw φ [rad]: half-widths along
  /// (u_f, u_l) [m/s]; negative if φ leaves no room. RT-safe.
  void translationBox(double step_yaw, double& max_u_forward, double& max_u_lateral) const noexcept;
};

/// The nearest reachable command to `requested` (header comment): writes `out`,
/// returns kWalkCommandOk, kWalkCommandSaturated or kWalkCommandInvalid (out = 0). RT-safe.
std::uint32_t saturateWalkCommand(const WalkCommandLimits& limits, const WalkCommand& requested,
                                  WalkCommand& out) noexcept;

/// The command a walk from rest starts with: the nearest reachable command to
/// `requested`, each axis limited to one step (T_s) of its acceleration from
/// zero (what the gait initiation can aim at, and where the limiter's ramp
/// continues). Writes `out`; status bits as saturateWalkCommand, plus
/// kWalkCommandRateLimited if the step's ramp cut it. RT-safe.
std::uint32_t walkStartCommand(const WalkCommandLimits& limits, const WalkCommand& requested,
                               WalkCommand& out) noexcept;

/// The rate limit: the applied command moves toward the saturated request by
/// at most the limits' accelerations × dt per axis, and stays reachable on the way.
class WalkCommandLimiter {
 public:
  /// Validates `limits` (throws std::invalid_argument naming the field). Not RT-safe.
  explicit WalkCommandLimiter(const WalkCommandLimits& limits);

  const WalkCommandLimits& limits() const { return limits_; }

  /// The applied command becomes `applied` (saturated; zero by default: at rest). RT-safe.
  void reset(const WalkCommand& applied = WalkCommand{}) noexcept;
  /// A walk from rest: reset to zero, then one step (T_s) of the ramp toward
  /// `requested`. Returns the status; applied() is the gait initiation's command. RT-safe.
  std::uint32_t start(const WalkCommand& requested) noexcept;
  /// One update dt [s] later (dt ≤ 0 or non-finite: no move). Returns the
  /// status bits (saturated / invalid: of the request; rate-limited: applied
  /// ≠ target). RT-safe.
  std::uint32_t update(const WalkCommand& requested, double dt) noexcept;

  const WalkCommand& applied() const { return applied_; }  ///< what the MPC should use now
  const WalkCommand& target() const { return target_; }    ///< the saturated request
  std::uint32_t status() const { return status_; }        ///< of the last update / start

 private:
  WalkCommandLimits limits_;
  WalkCommand applied_{}, target_{};
  std::uint32_t status_{kWalkCommandOk};
};

}  // namespace poise
