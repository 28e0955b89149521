// GaitScheduler — the phase machine of walking at 1 kHz: which foot is in
// contact, which swings, how fast a contact is loaded or unloaded, and where
// the swing foot goes (between MPC updates).
//
// Conventions. Feet are indexed 0 = left, 1 = right (the WBC's order: x =
// [v̇; w_left; w_right]); FootSide (lipm_mpc.hpp) names them. World frame, z
// up, SI units; p_foot_world is the sole frame's origin (see swing_trajectory.hpp).
// Times: t_phase since the phase began [s]; every duration is planned at the
// phase's start (a timing change applies to later phases).
//
// Phases (GaitPhase):
//   kStanding        both feet in contact, ramps 1, nothing scheduled.
//   kStarting        start from standing: double support of start_shift_duration
//                    while the CoM moves over the first stance foot; the first
//                    swing foot unloads over the last unload_ramp_duration.
//   kSingleSupport   swing_side follows the SwingTrajectory to its target; ends
//                    at the detected touchdown (below).
//   kDoubleSupport   double_support_duration after a touchdown: the landed foot
//                    loads over the first load_ramp_duration, the trailing foot
//                    unloads over the last unload_ramp_duration, then lifts off.
//   kStopping        the last double support (a stop was requested): the landed
//                    foot loads, nobody unloads; after double_support_duration →
//                    kStanding.
// Sequence: Standing → Starting → SS(first) → DS → SS(other) → DS → … →
// SS → Stopping → Standing. A stop request takes effect at the next touchdown
// (in kDoubleSupport before the unload began: at once, the phase becomes
// kStopping keeping its clock; in kStarting before the unload: back to
// kStanding). A start request while kStopping is kept and starts the walk from
// kStanding. A started unload is never reversed (its ramp stays monotonic).
//
// Contact force ramps (per foot, force_scale ∈ [0, 1]; normal_force_max =
// force_scale · full_normal_force [N]). Shape: the C¹ smoothstep
// s(u) = 3u² − 2u³, u = elapsed / ramp duration: monotonic, continuous with a
// continuous rate (zero at both ends), so a WBC bound f_z ≤ normal_force_max
// moves without a kink. Unloading: 1 → 0 over the last unload_ramp_duration
// before lift-off, in_contact stays true until lift-off (at force_scale 0);
// loading: 0 → 1 over the first load_ramp_duration after touchdown, in_contact
// true from touchdown. Invariant (validated: load + unload ≤ double support):
// the two ramps of a double support never overlap, so at every instant one
// foot in contact has force_scale 1 — the feet together can always carry
// full_normal_force.
//
// Touchdown detection: one ContactDetector per foot (estimation's F/T
// normal-force detector: hysteresis force_on/force_off and a dwell of
// dwell_ticks) is fed every tick. The swing foot's touchdown is accepted when
// its detector reports contact and the swing has lasted at least
// min_touchdown_fraction · T_ss (an earlier contact is a scuff, not a
// landing; a persisting one is accepted then). A contact within
// on_schedule_window before T_ss is accepted whatever that fraction: it is the
// planned landing, a few ms early (a swing target below the ground plane meets
// it before T_ss). Timing, with T_ss the planned swing and t_td the accepted
// touchdown:
//   on schedule  T_ss − on_schedule_window ≤ t_td < T_ss: support switches at
//          once and the double support is longer by the advance T_ss − t_td
//          (GaitOutput::touchdown_advance), so the lift-off keeps its time: the
//          WBC plans the landed foot's load from the contact on, instead of a
//          swing task pressing a free foot into the floor until T_ss;
//   early  t_td < T_ss − touchdown_tolerance (and not on schedule): support
//          switches at once, the double support starts now (the whole schedule
//          moves earlier);
//   late   t_td > T_ss + touchdown_tolerance: after T_ss the swing reference
//          keeps descending at a bounded speed (SwingTrajectory's late
//          descent) until contact; at T_ss + max_late_duration the
//          touchdown_timeout event is raised once and touchdown_overdue stays
//          set. The scheduler keeps waiting in single support: it never
//          unloads the only foot in contact. Recovery (stop, a capture step)
//          is the balance layer's decision.
// The support feet's detectors are reported (contact_detected), not acted on:
// a support foot that loses its load (tipping, slipping) is the balance
// layer's signal, not a phase change. Layering: the detector is estimation's
// Eigen-only ContactDetector (poise_planning links poise_estimation for it; no
// Pinocchio), with the same hysteresis and dwell semantics as the EKF's contacts.
//
// MPC hand-off. The MPC (LipmMpc) plans with a step of T_s during which the
// ZMP sits on the stance foot; with the defaults T_ss + T_ds = 0.3 + 0.1 =
// 0.4 s = the MPC's T_s. Each plan's first footstep (the next touchdown)
// reaches the scheduler through applyPlan() (or setFootstepTarget()); a swing
// in progress is re-targeted C². The scheduler's time_to_touchdown (+ T_ds/2,
// the middle of the weight transfer, if the ZMP switch is modelled there) is
// the MPC's time_remaining; stance_side its stance foot.
//
// How the WBC consumes GaitOutput (per foot k):
//   WbcReferences::in_contact[k]          = feet[k].in_contact
//   WbcReferences::normal_force_scale[k]  = feet[k].normal_force_max / WbcConfig::max_normal_force
//                                           (or feet[k].force_scale directly if the WBC's
//                                           max_normal_force is the load scale)
//   swing task (when !in_contact):  p_foot = reference.p_foot_world,
//     R_foot = Rz(reference.yaw_foot), v_foot = [v_foot_world; 0, 0, yaw_rate_foot],
//     a_foot = [a_foot_world; 0, 0, yaw_acceleration_foot].
//
// Model/Data: GaitSchedulerConfig is validated once (constructor; throws
// std::invalid_argument "<field> = <value>: expected <range>"). reset(),
// the commands, setFootstepTarget(), applyPlan(), setStepTiming() and
// update() are RT-safe: no allocation, no exception.
#pragma once

#include "poise/common/types.hpp"
#include "poise/estimation/contact_detector.hpp"
#include "poise/planning/lipm_mpc.hpp"
#include "poise/planning/swing_trajectory.hpp"

#include <array>
#include <cstdint>

namespace poise {

enum class GaitPhase : std::uint8_t {
  kStanding = 0,
  kStarting,
  kSingleSupport,
  kDoubleSupport,
  kStopping,
};
const char* to_string(GaitPhase p);

/// 0 for the left foot, 1 for the right (the WBC's order).
constexpr int footIndex(FootSide side) { return side == FootSide::kLeft ? 0 : 1; }
constexpr FootSide otherSide(FootSide side) { return side == FootSide::kLeft ? FootSide::kRight : FootSide::kLeft; }

/// The C¹ ramp 3u² − 2u³ of u clamped to [0, 1] (monotonic, zero slope at both ends). RT-safe.
double smoothRamp(double u);

struct GaitSchedulerConfig {
  double single_support_duration{0.3};  ///< T_ss: planned swing [s], [0.1, 5] (≥ 2 swing.min_retarget_time)
  double double_support_duration{0.1};  ///< T_ds [s], [0.01, 5]
  double start_shift_duration{0.5};     ///< kStarting's double support [s], [unload_ramp_duration, 10]
  double load_ramp_duration{0.04};      ///< 0 → 1 after touchdown [s], (0, T_ds − unload_ramp_duration]
  double unload_ramp_duration{0.04};    ///< 1 → 0 before lift-off [s], (0, T_ds − load_ramp_duration]
  double full_normal_force{900.0};      ///< normal_force_max at force_scale 1 [N], (0, 1e5]
  double min_touchdown_fraction{0.5};   ///< contacts before this · T_ss are not touchdowns, [0, 1]
  double touchdown_tolerance{0.02};     ///< |t_td − T_ss| ≤ this: on time [s], [0, 1]
  /// A contact at most this long before T_ss is the touchdown, and keeps the
  /// schedule (the double support absorbs the advance) [s], [0, 0.5 T_ss]; 0: off.
  double on_schedule_window{0.0};
  double max_late_duration{0.15};       ///< late beyond this after T_ss: touchdown_timeout [s], (0, 5]
  SwingTrajectoryConfig swing;          ///< the swing-foot shape
  ContactDetectorConfig contact;        ///< the per-foot F/T touchdown detector

  template <class V>
  static void fields(V& v) {
    using C = GaitSchedulerConfig;
    using field::in;
    v("single_support_duration", &C::single_support_duration, field::any(), "s",
      "T_ss: planned swing, in [max(0.1, 2 swing.min_retarget_time), 5]");
    v("double_support_duration", &C::double_support_duration, in(0.01, 5.0, "in [0.01, 5] s"), "s", "T_ds");
    v("start_shift_duration", &C::start_shift_duration, field::any(), "s",
      "weight shift from standing before the first lift-off, in [unload_ramp_duration, 10]");
    v("load_ramp_duration", &C::load_ramp_duration, in(1e-6, 5.0, "in (0, 5] s"), "s",
      "force ramp 0 → 1 after touchdown; ≤ T_ds − unload_ramp_duration");
    v("unload_ramp_duration", &C::unload_ramp_duration, in(1e-6, 5.0, "in (0, 5] s"), "s", "force ramp 1 → 0 before lift-off");
    v("full_normal_force", &C::full_normal_force, in(1e-6, 1e5, "in (0, 1e5] N"), "N", "normal_force_max at force_scale 1");
    v("min_touchdown_fraction", &C::min_touchdown_fraction, in(0.0, 1.0), "",
      "contacts before this fraction of T_ss are not touchdowns");
    v("touchdown_tolerance", &C::touchdown_tolerance, in(0.0, 1.0, "in [0, 1] s"), "s",
      "|t_touchdown − T_ss| within this is on time");
    v("on_schedule_window", &C::on_schedule_window, field::any(), "s",
      "a contact at most this long before T_ss is the touchdown and keeps the schedule, in [0, 0.5 T_ss]; 0: off");
    v("max_late_duration", &C::max_late_duration, in(1e-6, 5.0, "in (0, 5] s"), "s",
      "late beyond this after T_ss: touchdown_timeout");
    v("swing", &C::swing, field::any(), "", "the swing-foot shape (SwingTrajectoryConfig)");
    v("contact", &C::contact, field::any(), "", "the per-foot F/T touchdown detector (ContactDetectorConfig)");
  }

  /// Throws std::invalid_argument naming the field, its value and the valid
  /// range (nested configs as "swing.<field>", "contact.<field>"). Not RT-safe.
  void validate() const;
};

/// One tick's measurements.
struct GaitInput {
  double dt{0.001};                                ///< time since the previous update [s], (0, 1]
  std::array<double, 2> normal_force{{0.0, 0.0}};  ///< F/T normal (compressive) force per foot [N]
  /// Measured sole poses (world) used at lift-off (the swing starts where the
  /// foot is: no jump of the swing task's error) and at touchdown (held as the
  /// support pose). Ignored when foot_pose_valid is false (the references are used).
  std::array<Vec3, 2> p_foot_world{{Vec3::Zero(), Vec3::Zero()}};
  std::array<double, 2> yaw_foot{{0.0, 0.0}};      ///< [rad]
  bool foot_pose_valid{false};
};

/// What happened this tick (all false on most ticks). `side` is the foot the
/// lift-off / touchdown / timeout refers to.
struct GaitEvents {
  bool walking_started{false};   ///< left kStanding (kStarting began)
  bool walking_stopped{false};   ///< entered kStanding
  bool liftoff{false};
  bool touchdown{false};
  bool early_touchdown{false};   ///< with touchdown: before T_ss − tolerance
  bool late_touchdown{false};    ///< with touchdown: after T_ss + tolerance
  bool touchdown_timeout{false};  ///< T_ss + max_late_duration passed without contact (once per step)
  FootSide side{FootSide::kLeft};
};

/// One foot's part of the output.
struct FootGaitState {
  bool in_contact{true};         ///< the WBC's contact constraint is on
  bool swinging{false};          ///< following the swing reference
  bool contact_detected{true};   ///< the F/T detector's state
  double force_scale{1.0};       ///< ramp factor ∈ [0, 1] (0 while swinging)
  double normal_force_max{0.0};  ///< force_scale · full_normal_force [N]
  /// Swinging: the swing trajectory; in contact: the held support pose at rest.
  SwingSample reference;
};

struct GaitOutput {
  GaitPhase phase{GaitPhase::kStanding};
  /// The support foot in kSingleSupport; in double support the foot that
  /// stays (the one landed last; in kStarting the first stance foot).
  FootSide stance_side{FootSide::kRight};
  /// kSingleSupport: the swinging foot; kStarting / kDoubleSupport: the foot
  /// that lifts next; otherwise the next first swing (as last commanded).
  FootSide swing_side{FootSide::kLeft};
  double time_in_phase{0.0};      ///< [s]
  double phase_duration{0.0};     ///< planned [s] (kSingleSupport: T_ss; kStanding: 0)
  double time_to_liftoff{0.0};    ///< until the next lift-off [s] (0 when none scheduled or swinging)
  double time_to_touchdown{0.0};  ///< until the next planned touchdown [s] (0 when none or overdue)
  /// kDoubleSupport / kStopping after an on-schedule touchdown: how long before
  /// T_ss it came [s] (phase_duration includes it: the planned double support
  /// begins at time_in_phase = touchdown_advance); 0 otherwise.
  double touchdown_advance{0.0};
  int step_index{0};              ///< touchdowns since the walk started
  bool touchdown_late{false};     ///< swinging past T_ss (late descent)
  bool touchdown_overdue{false};  ///< swinging past T_ss + max_late_duration
  bool stop_pending{false};       ///< a stop will take effect at the next touchdown
  GaitEvents events;
  std::array<FootGaitState, 2> feet{};  ///< [left, right]
};

/// Result of a footstep target hand-off.
enum class FootstepUpdate : std::uint8_t {
  kRetargeted = 0,  ///< the foot is swinging: its trajectory now goes there (C²)
  kStored,          ///< the foot is in support: used at its next lift-off
  kFrozen,          ///< the foot is swinging too close to (or past) touchdown: ignored
  kInvalid,         ///< non-finite input, empty/invalid plan: ignored
};
const char* to_string(FootstepUpdate u);

class GaitScheduler {
 public:
  /// Validates the config (throws std::invalid_argument). Starts kStanding
  /// with both feet at the origin: call reset() with the feet's poses.
  explicit GaitScheduler(const GaitSchedulerConfig& config = GaitSchedulerConfig{});

  /// kStanding on both feet at these sole poses (world [m], yaw [rad]); clears
  /// commands, targets and the step count; the detectors start in contact. RT-safe.
  void reset(const Vec3& p_left_world, double yaw_left, const Vec3& p_right_world, double yaw_right);

  /// Start walking (from kStanding; kept if kStopping) with this foot swinging first. RT-safe.
  void requestStart(FootSide first_swing);
  /// End the walk in double support at the next touchdown (see the header). RT-safe.
  void requestStop();

  /// The footstep the `side` foot lands on next (world [m], yaw [rad]). RT-safe.
  FootstepUpdate setFootstepTarget(FootSide side, const Vec3& p_target_world, double yaw_target);
  /// The plan's first footstep (footsteps_world row 0, footstep_yaw, footstep_side)
  /// at ground height z_ground [m]: setFootstepTarget() for that foot. kInvalid
  /// if the plan is empty, kInvalidInput, or names the foot in support during
  /// single support. RT-safe.
  FootstepUpdate applyPlan(const LipmPlan& plan, double z_ground = 0.0);

  /// The swing in progress lands sooner: its T_ss becomes `single_support` [s] (the swing re-timed C²,
  /// SwingTrajectory::retime; the double support after it keeps T_ds). False (unchanged) outside
  /// kSingleSupport, or if it is not shorter than the current T_ss, below the config's lower bound, or too
  /// close to now for the swing to be re-timed. RT-safe.
  bool shortenSwing(double single_support);

  /// New T_ss and T_ds [s] for phases that start after this call; false (and
  /// unchanged) if they break the config's ranges (incl. the ramps fitting in T_ds). RT-safe.
  bool setStepTiming(double single_support, double double_support);

  /// One tick: advances the phase clock by dt, feeds the detectors, switches
  /// phases, writes `out` (every field, events reset). A non-finite or out of
  /// range dt advances nothing (the detectors still run) and returns false. RT-safe.
  bool update(const GaitInput& in, GaitOutput& out);

  GaitPhase phase() const { return phase_; }
  const SwingTrajectory& swingTrajectory() const { return swing_; }
  const ContactDetector& detector(FootSide side) const { return detectors_[footIndex(side)]; }
  const GaitSchedulerConfig& config() const { return config_; }
  double singleSupportDuration() const { return t_ss_next_; }  ///< T_ss for the next swing [s]
  double doubleSupportDuration() const { return t_ds_next_; }  ///< T_ds for the next double support [s]

 private:
  void enter(GaitPhase phase, double duration);
  void liftOff(const GaitInput& in, GaitEvents& ev);
  void touchDown(const GaitInput& in, GaitEvents& ev);
  void writeOutput(GaitOutput& out) const;
  double forceScale(int foot) const;

  GaitSchedulerConfig config_;
  SwingTrajectory swing_;
  std::array<ContactDetector, 2> detectors_;

  GaitPhase phase_{GaitPhase::kStanding};
  double t_phase_{0.0};
  double phase_duration_{0.0};
  double t_ss_next_{0.3}, t_ds_next_{0.1};  // latched into phase_duration_ at phase entry
  double t_ss_current_{0.3};                 // the swing in progress (or the next, in double support)
  double touchdown_advance_{0.0};            // this double support's on-schedule advance [s]
  FootSide swing_side_{FootSide::kLeft};     // swinging / lifting next
  FootSide stance_side_{FootSide::kRight};
  FootSide first_swing_{FootSide::kLeft};
  bool start_requested_{false};
  bool stop_requested_{false};
  bool timeout_reported_{false};
  int step_index_{0};
  std::array<Vec3, 2> p_support_world_{{Vec3::Zero(), Vec3::Zero()}};  // held support poses
  std::array<double, 2> yaw_support_{{0.0, 0.0}};
  std::array<Vec3, 2> p_target_world_{{Vec3::Zero(), Vec3::Zero()}};   // next footstep per foot
  std::array<double, 2> yaw_target_{{0.0, 0.0}};
  std::array<bool, 2> has_target_{{false, false}};
};

}  // namespace poise
