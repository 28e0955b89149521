// WalkingReference — the 1 kHz walking references of the BalanceController
// (a ReferenceSource): the latest LIPM plan (through the PlanMailbox) for the
// CoM, the GaitScheduler for the contacts, force ramps and swing feet.
//
// Each tick (update()):
//   1. fetch the newest plan from the mailbox; its first footstep (a ZMP
//      point) becomes the swing foot's target sole pose (footstep − R(yaw)·
//      zmp_offset_sole) if it is for the foot that swings next;
//   2. GaitScheduler::update on the measured F/T normal forces and the
//      estimated sole poses (touchdown detection, phase, ramps, swing sample);
//      then, in single support with support_base enabled, support-base
//      planning (support_base_stepping.hpp): a swing whose footstep cannot
//      catch the capture point is re-targeted (and maybe re-timed) by it, and
//      the CoM reference (step 3) follows the estimate while it is;
//   3. write WbcReferences (world frame):
//        in_contact[k], normal_force_scale[k] = normal_force_max / wbc max_normal_force;
//        swing feet: p_foot, R_foot = Rz(yaw), v_foot, a_foot from the swing sample;
//        CoM: x, y from LipmPlan::sample(t − t_state): p, v and a = ω² (c − p_zmp);
//             z at the standing height above the support feet, minus the
//             walking crouch (walking_com_lowering) (followGround:
//             the estimator's world frame drifts in height by a few mm a step
//             — leg odometry, a small pitch error over each step — so a CoM
//             height held in that frame would crouch the robot step by step);
//        posture: the standing posture, plus the crouch's change
//             (posture_offset_walking) and the arm swing (arm_swing);
//        CoM, torso and posture weight scales: blended from 1 (standing) to
//             the walking_*_weight_scale with the crouch's progress;
//        torso: the controller's attitude law, in the heading frame of the
//             feet (heading());
//   4. publish the MpcRequest: where the ZMP is now (the MPC's stance foot),
//      the time left until it moves (τ) and the clock the plan must be stamped with.
//
// Timing contract with the LIPM (whose ZMP jumps between footsteps): the ZMP
// moves from the trailing to the leading foot in the middle of each double
// support. So the MPC's stance is the trailing foot during the first half of
// a double support (τ = T_ds/2 − t_phase) and the landed foot afterwards and
// in single support (τ = time_to_touchdown + T_ds/2). T_ss + T_ds must be the
// MPC's T_s (checked by the Python scheduler).
//
// Phases without a plan:
//   standing        CoM held at the standing reference;
//   starting        the gait initiation (choice): a LIPM segment with the ZMP
//                   held toward the first swing foot (and behind the CoM when
//                   starting forward) until T_ds/2 before lift-off, then on
//                   the stance foot, sized so the CoM's DCM reaches the
//                   periodic gait's when the ZMP moves: laterally the speed
//                   toward the stance foot ω (w/2) tanh(ω T_s/2), along the
//                   start's velocity command v the offset v T_s / (e^{ω T_s} − 1)
//                   ahead of the stance foot's ZMP. The first step starts on
//                   the orbit (from rest at the midline, the stance foot alone
//                   would tip the CoM toward the swing side, and from rest
//                   over it in x the first footstep lands behind).
//                   The MPC takes over at the ZMP switch (MpcRequest valid);
//   stopping        a quintic from the CoM reference state to rest over the
//                   mid-point of the feet' ZMP points, over stop_duration;
//                   plans are ignored until the next start.
// A plan older than its horizon is clamped by LipmPlan::sample (the CoM then
// rests on the last footstep): the scheduler must keep posting.
//
// Model/Data: the config is validated in the constructor (std::invalid_argument
// naming the field). update(), the commands and the accessors are RT-safe.
#pragma once

#include "poise/common/fields.hpp"
#include "poise/control/balance/reference_source.hpp"
#include "poise/control/walking/plan_mailbox.hpp"
#include "poise/control/walking/support_base_stepping.hpp"
#include "poise/control/walking/zmp_model_feedforward.hpp"
#include "poise/planning/gait_scheduler.hpp"
#include "poise/planning/swing_trajectory.hpp"
#include "poise/planning/walk_command.hpp"

#include <array>
#include <cstdint>

namespace poise {

struct WalkingReferenceConfig {
  GaitSchedulerConfig gait;        ///< phases, ramps, swing, touchdown detection
  double gravity{9.81};            ///< g of the LIPM [m/s²], > 0
  double z_com{0.85};              ///< the LIPM's CoM height (the MPC's) [m], (0, 5]
  double step_duration{0.4};       ///< the MPC's T_s [s]: must be T_ss + T_ds
  /// The ZMP point of a foot (the MPC's footstep) in its sole frame [m]:
  /// where the standing CoM sits over the sole (ahead of the ankle).
  Vec2 zmp_offset_sole{0.02, 0.0};
  double stop_duration{0.8};       ///< CoM to rest over the feet after a stop [s], [0.1, 10]
  /// The swing target sits this far below the support sole's plane [m], [0, 0.05]:
  /// the foot lands firmly (and the F/T sees force_on) despite estimation and
  /// tracking errors of a few mm; the contact constraint takes over at touchdown.
  /// The plane is the support sole's height as estimated when the target is set
  /// (each plan), not as held since its touchdown (a heel-first landing reads
  /// high by a few mm until the foot has rolled flat).
  double swing_target_depth{0.0};
  /// Longer steps land deeper [m of depth per m of step], [0, 0.5]: the target
  /// sits swing_target_depth + swing_depth_per_step_length · max(0, L −
  /// swing_depth_step_length) below, L the footstep's distance ahead of (or
  /// behind) the support foot along its heading [m]. The swing foot lags its
  /// reference more the faster it moves, so a longer (faster) step needs a
  /// deeper target to land firmly.
  double swing_depth_per_step_length{0.0};
  double swing_depth_step_length{0.0};  ///< L₀ of that ramp [m], [0, 2]
  /// How fast the CoM-height reference follows the support feet's height [Hz], [0.05, 20]
  double ground_follow_frequency{1.5};
  /// Multi-body ZMP compensation, a gain in [0, 1] (0: off). The LIPM's ZMP
  /// ignores the centroidal angular-momentum rate L̇ (mostly the swing leg's):
  /// with it, p_zmp = c − (h/g') c̈ − (L̇_y, −L̇_x)/(m g'), so a CoM that follows
  /// the LIPM exactly puts the measured ZMP off the plan by L̇/(m g') (of the order
  /// of the sole's size while walking). The CoM reference (x, y) therefore gains gain × the
  /// band-passed double integral of (−L̇_y, L̇_x)/(m h), with L̇ the WBC's rate
  /// of the previous tick (ReferenceContext::l_dot_com_world): the CoM wiggles
  /// by a few mm so that the feet need not carry L̇. Only the part above
  /// compensation_cutoff_frequency is followed: slow momentum (the hip strategy
  /// of a push, turning) keeps the CoM on its plan.
  double angular_momentum_compensation{0.0};
  /// Cut-off of that band-pass (1st-order high-pass, then a critically damped
  /// 2nd-order double integrator, both at this frequency) [Hz], [0.05, 5]
  double compensation_cutoff_frequency{0.2};
  /// The compensation's input, (−L̇_y, L̇_x)/(m h), is clipped to this per axis
  /// [m/s²], (0, 20]: the swing leg needs a few m/s², a push's hip strategy
  /// far more, and following that would undo it.
  double compensation_max_acceleration{2.0};
  /// The feedforward ZMP compensator (MAHRU-R §IV-B, zmp_model_feedforward.hpp): the
  /// average ZMP model ZMP = a x − b ẍ of a flexible robot (`poise sim zmp-model`), per
  /// axis of the feet's heading; while a plan drives the CoM, each of its segments between
  /// ZMP switches follows the effective pendulum λ = √(a/b) instead of the LIPM's, so
  /// that the model's ZMP is the plan's. b = 0: off on that axis (the default).
  double zmp_model_a_sagittal{1.0}, zmp_model_a_lateral{1.0};  ///< [-], (0, 3]
  double zmp_model_b_sagittal{0.0}, zmp_model_b_lateral{0.0};  ///< [s²], [0, 1]
  /// The CoM is lowered by this while walking [m], [0, 0.2] (a quintic over the
  /// start's weight shift, back over the stop): a leg stretched at standing
  /// (hip–ankle near the knee guard's λL) cannot reach a footstep ahead or
  /// behind without it, and the WBC's knee guard then drops and vaults the CoM
  /// every step. z_com (the LIPM's) is the walking height.
  double walking_com_lowering{0.0};
  /// The posture reference's change at the full crouch (joints, the WBC's
  /// q_posture order, nv − 6) [rad], |·| ≤ 1; scaled with the crouch's progress.
  /// Without it the standing posture task holds the knees against the lowered
  /// CoM and most of the crouch is lost. Empty: no change. Its size must be
  /// the controller's q_posture size (checked at activate()).
  VecX posture_offset_walking;
  /// Arm swing (joints, the WBC's q_posture order, nv − 6) [rad/m], |·| ≤ 5:
  /// the posture reference gains lead × arm_swing and its velocity reference
  /// is lead_rate × arm_swing (if sized; momentum coordination then sets the
  /// joints it selects about it), with lead the right foot's reference ahead of the
  /// left's along the heading [m]. The arms swing against the legs (the left
  /// shoulder forward as the right foot leads), so their yaw momentum
  /// cancels part of the legs' (L_z, the whole body's transverse excursion).
  /// Zero with the feet side by side. Empty: no swing. Size checked at activate().
  VecX arm_swing;
  /// The WBC's torso and posture weights while walking, as factors on w_torso
  /// and w_posture, (0, 1] (1: the standing weights). They blend in with the
  /// crouch's progress (start) and back out over the stop (WbcReferences::
  /// torso_weight_scale, posture_weight_scale). A stiff torso sends the swing
  /// leg's whole reaction through the stance hip to the ankle (the CoP pinned
  /// at the toe), and the posture task holds the
  /// stance leg against the CoM task (the CoP pinned at the inner edge).
  double walking_torso_weight_scale{1.0};
  double walking_posture_weight_scale{1.0};
  /// The same for the waist, the joints between the base and the torso frame
  /// (WbcReferences::waist_posture_weight_scale), (0, 1]: with the torso task
  /// soft, a waist that pitches or rolls holds the pelvis to the torso only
  /// through its posture.
  double walking_waist_posture_weight_scale{1.0};
  /// The same for w_com, [1, 10] (WbcReferences::com_weight_scale): with the
  /// torso sharing the swing leg's momentum, the CoM task otherwise loses the
  /// acceleration the LIPM plans, and the ZMP leaves its plan.
  double walking_com_weight_scale{1.0};
  /// The CoM law's gains while walking, as factors on the WBC's kp_com / kd_com
  /// along the feet's heading (sagittal) and across it (lateral), (0, 4] (1: the
  /// standing gains); blended in and out like the weight scales
  /// (WbcReferences::com_kp_scale, com_kd_scale; the vertical keeps 1). In
  /// single support the ZMP is the CoM's acceleration: an error δc at the step
  /// frequency f costs (z/g)(2πf)² δc of ZMP (about 20 mm per mm at z 0.85 m,
  /// f 2.5 Hz). The standing gains (kp 100/s², kd 20/s) answer the CoM's
  /// mm-sized wobble about the plan (from the swing leg's momentum and the
  /// double support) with tens of mm of CoP off the plan; lower sagittal gains
  /// let the CoM wobble a little more and the CoP follow its plan.
  double walking_com_kp_scale_sagittal{1.0};
  double walking_com_kd_scale_sagittal{1.0};
  double walking_com_kp_scale_lateral{1.0};
  double walking_com_kd_scale_lateral{1.0};
  double max_normal_force{1500.0}; ///< the WBC's max_normal_force [N] (normal_force_scale's unit), > 0
  /// F/T sensor origin above the sole plane along the sole's z [m], [0, 0.2]: the
  /// lever arm of the measured ZMP (e.g. the top of a sole plate).
  double ft_sensor_height{0.02};
  /// Support-base planning (support_base_stepping.hpp): a swing whose MPC footstep cannot catch the robot lands
  /// where the planner puts it. Off by default.
  SupportBaseSteppingConfig support_base;

  template <class V>
  static void fields(V& v) {
    using C = WalkingReferenceConfig;
    using field::in;
    v("gait", &C::gait, field::any(), "", "phases, ramps, swing, touchdown detection (GaitSchedulerConfig)");
    v("gravity", &C::gravity, in(1e-6, 1e3, "in (0, 1000] m/s²"), "m/s²", "g of the LIPM");
    v("z_com", &C::z_com, in(1e-6, 5.0, "in (0, 5] m"), "m", "the LIPM's CoM height (the MPC's)");
    v("step_duration", &C::step_duration, in(1e-3, 5.0, "in (0, 5] s"), "s", "the MPC's T_s = T_ss + T_ds");
    v("zmp_offset_sole", &C::zmp_offset_sole, field::any(), "m",
      "a foot's ZMP point (the MPC footstep) in its sole frame, each in [-0.5, 0.5]");
    v("stop_duration", &C::stop_duration, in(0.1, 10.0, "in [0.1, 10] s"), "s", "CoM to rest over the feet after a stop");
    v("swing_target_depth", &C::swing_target_depth, in(0.0, 0.05, "in [0, 0.05] m"), "m",
      "the swing target sits this far below the support sole's plane");
    v("swing_depth_per_step_length", &C::swing_depth_per_step_length, in(0.0, 0.5, "in [0, 0.5] m/m"), "m/m",
      "longer steps land deeper: + this × max(0, L − swing_depth_step_length)");
    v("swing_depth_step_length", &C::swing_depth_step_length, in(0.0, 2.0, "in [0, 2] m"), "m", "L₀ of that ramp");
    v("ground_follow_frequency", &C::ground_follow_frequency, in(0.05, 20.0, "in [0.05, 20] Hz"), "Hz",
      "how fast the CoM-height reference follows the support feet's height");
    v("angular_momentum_compensation", &C::angular_momentum_compensation, in(0.0, 1.0), "",
      "multi-body ZMP compensation gain (0: off)");
    v("compensation_cutoff_frequency", &C::compensation_cutoff_frequency, in(0.05, 5.0, "in [0.05, 5] Hz"), "Hz",
      "cut-off of the compensation's band-pass");
    v("zmp_model_a_sagittal", &C::zmp_model_a_sagittal, in(1e-6, 3.0, "in (0, 3]"), "",
      "the ZMP model's a along the heading (feedforward ZMP compensator)");
    v("zmp_model_a_lateral", &C::zmp_model_a_lateral, in(1e-6, 3.0, "in (0, 3]"), "", "the ZMP model's a across it");
    v("zmp_model_b_sagittal", &C::zmp_model_b_sagittal, in(0.0, 1.0, "in [0, 1] s²"), "s²",
      "the ZMP model's b along the heading (0: no compensation)");
    v("zmp_model_b_lateral", &C::zmp_model_b_lateral, in(0.0, 1.0, "in [0, 1] s²"), "s²",
      "the ZMP model's b across it (0: no compensation)");
    v("compensation_max_acceleration", &C::compensation_max_acceleration, in(1e-6, 20.0, "in (0, 20] m/s²"), "m/s²",
      "the compensation's input is clipped to this per axis");
    v("walking_com_lowering", &C::walking_com_lowering, in(0.0, 0.2, "in [0, 0.2] m"), "m",
      "the CoM is lowered by this while walking");
    v("posture_offset_walking", &C::posture_offset_walking, field::any(), "rad",
      "posture reference change at the full crouch (nv − 6 joints, each in [-1, 1]; empty: none)");
    v("arm_swing", &C::arm_swing, field::any(), "rad/m",
      "posture change per metre of the right foot's lead over the left (nv − 6, each in [-5, 5]; empty: none)");
    v("walking_torso_weight_scale", &C::walking_torso_weight_scale, in(1e-6, 1.0, "in (0, 1]"), "",
      "factor on the WBC's w_torso while walking");
    v("walking_posture_weight_scale", &C::walking_posture_weight_scale, in(1e-6, 1.0, "in (0, 1]"), "",
      "factor on the WBC's w_posture while walking, but the waist's");
    v("walking_waist_posture_weight_scale", &C::walking_waist_posture_weight_scale, in(1e-6, 1.0, "in (0, 1]"), "",
      "factor on the WBC's w_posture for the waist (the joints between the base and the torso frame) while walking");
    v("walking_com_weight_scale", &C::walking_com_weight_scale, in(1.0, 10.0), "", "factor on the WBC's w_com while walking");
    v("walking_com_kp_scale_sagittal", &C::walking_com_kp_scale_sagittal, in(1e-6, 4.0, "in (0, 4]"), "",
      "factor on kp_com along the feet's heading while walking");
    v("walking_com_kd_scale_sagittal", &C::walking_com_kd_scale_sagittal, in(1e-6, 4.0, "in (0, 4]"), "",
      "factor on kd_com along the feet's heading while walking");
    v("walking_com_kp_scale_lateral", &C::walking_com_kp_scale_lateral, in(1e-6, 4.0, "in (0, 4]"), "",
      "factor on kp_com across the feet's heading while walking");
    v("walking_com_kd_scale_lateral", &C::walking_com_kd_scale_lateral, in(1e-6, 4.0, "in (0, 4]"), "",
      "factor on kd_com across the feet's heading while walking");
    v("max_normal_force", &C::max_normal_force, in(1e-6, 1e6, "in (0, 1e6] N (the WBC's max_normal_force)"), "N",
      "the WBC's max_normal_force (normal_force_scale's unit)");
    v("ft_sensor_height", &C::ft_sensor_height, in(0.0, 0.2, "in [0, 0.2] m"), "m",
      "F/T sensor origin above the sole plane (the measured ZMP's lever arm)");
    v("support_base", &C::support_base, field::any(), "",
      "support-base planning: re-plan a swing whose MPC footstep cannot catch the robot (SupportBaseSteppingConfig)");
  }

  /// Throws std::invalid_argument naming the field, its value and the range. Not RT-safe.
  void validate() const;
};

/// What the MPC scheduler needs from the tick (world frame).
struct MpcRequest {
  bool valid{false};                      ///< false: no plan wanted now (standing, stopping, early start)
  double t_state{0.0};                    ///< stamp the plan with this clock [s]
  FootSide stance_side{FootSide::kRight}; ///< the foot holding the ZMP now
  Vec2 p_stance_world{Vec2::Zero()};      ///< its ZMP point [m]
  double stance_yaw{0.0};                 ///< its heading [rad]
  double time_remaining{0.0};             ///< τ until the ZMP moves to the next footstep [s]
  Vec2 c_com_world{Vec2::Zero()};         ///< estimated CoM at t_state [m]
  Vec2 v_com_world{Vec2::Zero()};         ///< [m/s]
  Vec2 c_ref_world{Vec2::Zero()};         ///< the CoM reference at t_state [m] (for state blending)
  Vec2 v_ref_world{Vec2::Zero()};         ///< [m/s]
};

/// Per-tick values for logging.
struct WalkingTelemetry {
  GaitPhase phase{GaitPhase::kStanding};
  int step_index{0};
  Vec3 zmp_ref{Vec3::Zero()};             ///< the plan's (or start/stop) ZMP reference [m], world
  /// ZMP of the measured F/T wrenches at the estimated soles [m], world (feet
  /// above 15 N only; the previous value while none carries load)
  Vec3 zmp_measured{Vec3::Zero()};
  double plan_age{0.0};                   ///< t − t_state of the plan in use [s] (0 without)
  std::uint64_t plans_used{0};            ///< plans fetched from the mailbox
  std::uint64_t footsteps_rejected{0};    ///< first footsteps the scheduler refused (frozen / invalid)
  bool touchdown_overdue{false};
};

class WalkingReference final : public ReferenceSource {
 public:
  /// `mailbox` must outlive this object and be sized for the MPC's horizon.
  WalkingReference(const WalkingReferenceConfig& config, PlanMailbox& mailbox);

  /// Throws std::invalid_argument if posture_offset_walking or arm_swing is
  /// non-empty and not the size of ref.q_posture (a configuration error, before any step).
  void activate(const ReferenceContext& ctx, WbcReferences& ref) override;
  void update(const ReferenceContext& ctx, WbcReferences& ref) noexcept override;
  /// The mean of the two feet's yaw references minus its value at activate()
  /// (continuous: the swing yaw is a quintic), and its rate. RT-safe.
  void heading(double& yaw, double& yaw_rate) const noexcept override;

  /// Walking commands (take effect through the scheduler, see gait_scheduler.hpp). RT-safe.
  /// v_start_heading: the walk's first velocity command (forward, lateral in
  /// the feet's heading frame) [m/s]. The gait initiation aims the CoM's DCM
  /// at the periodic gait's for it, so the first step lands ahead; zero (or
  /// not finite): the CoM leaves from rest over the stance foot's ZMP in the
  /// walking direction, and the LIPM's first footstep lands behind it.
  /// With command limits set (setCommandLimits), v_start_heading is first
  /// brought to what a start from rest can reach (walkStartCommand): a start
  /// aimed at an unreachable gait puts the DCM beyond every reachable footstep.
  void requestStart(FootSide first_swing, const Vec2& v_start_heading = Vec2::Zero()) {
    Vec2 v = v_start_heading.allFinite() ? v_start_heading : Vec2::Zero();
    if (has_command_limits_) {
      WalkCommand c;
      walkStartCommand(command_limits_, WalkCommand{v.x(), v.y(), 0.0}, c);
      v = Vec2(c.forward, c.lateral);
    }
    v_start_heading_ = v;
    scheduler_.requestStart(first_swing);
  }
  /// The walking command's limits (WalkCommandLimits::fromMpcConfig of the
  /// MPC that plans for this reference). Validates (throws std::invalid_argument
  /// naming the field). Not RT-safe.
  void setCommandLimits(const WalkCommandLimits& limits) {
    limits.validate();
    command_limits_ = limits;
    has_command_limits_ = true;
  }
  bool hasCommandLimits() const { return has_command_limits_; }
  const WalkCommandLimits& commandLimits() const { return command_limits_; }
  /// The start velocity the last requestStart() used (heading frame) [m/s].
  const Vec2& startVelocity() const { return v_start_heading_; }
  void requestStop() { scheduler_.requestStop(); }

  double time() const { return t_; }                       ///< clock since activate() [s]
  const MpcRequest& mpcRequest() const { return request_; }
  const GaitOutput& gait() const { return gait_; }
  const WalkingTelemetry& telemetry() const { return telemetry_; }
  const GaitScheduler& scheduler() const { return scheduler_; }
  const WalkingReferenceConfig& config() const { return config_; }
  double omega() const { return omega_; }
  /// Support-base planning's state in the last tick. RT-safe.
  const SupportBaseSteppingState& supportBase() const { return support_base_.state(); }

 private:
  Vec2 zmpPoint(const Vec3& p_sole_world, double yaw) const;
  double meanFootYaw() const noexcept;  // the feet's mean heading (world yaw) [rad]
  void swingArms(WbcReferences& ref) const noexcept;  // adds the swing to q_posture, sets v_posture
  void applyFootstep(const LipmPlan& plan, const ReferenceContext& ctx);
  // the swing sole's target for a footstep's sole (x, y) [m] and yaw: below the support sole by the landing depth
  Vec3 swingTarget(FootSide side, double x_sole, double y_sole, const ReferenceContext& ctx) const;
  // support-base planning in single support: may re-plan the swing (then the CoM follows the estimate)
  void planSupportBase(const ReferenceContext& ctx) noexcept;
  void startPrimitive(const WbcReferences& ref);
  void startStop(const WbcReferences& ref);
  void comFromPrimitive(double t, Vec2& c, Vec2& v, Vec2& p) const;
  void writeRequest(const ReferenceContext& ctx, const WbcReferences& ref);
  void measuredZmp(const ReferenceContext& ctx, double z_ground);
  void followGround(double dt) noexcept;
  void compensateAngularMomentum(const ReferenceContext& ctx, double com_height) noexcept;
  void refitWalkProgress(double target, double duration);

  WalkingReferenceConfig config_;
  PlanMailbox& mailbox_;
  GaitScheduler scheduler_;
  GaitOutput gait_;
  MpcRequest request_;
  WalkingTelemetry telemetry_;
  double omega_{0.0};
  double t_{0.0};
  double com_height_{0.0};        // standing CoM height above the support feet [m]
  // walking progress s: 0 → 1 over the start's weight shift, back over the stop
  // (the crouch is s · walking_com_lowering; the walking weight scales blend with s)
  QuinticSegment walk_progress_{};
  VecX q_stand_;                  // the standing posture reference (sized for posture_offset_walking / arm_swing)
  double z_ground_{0.0}, vz_ground_{0.0}, az_ground_{0.0};  // followed support height [m, m/s, m/s²]
  // multi-body ZMP compensation (x, y): high-pass state and the CoM offset [m, m/s, m/s²]
  Vec2 comp_in_prev_{Vec2::Zero()}, comp_hp_{Vec2::Zero()};
  Vec2 comp_p_{Vec2::Zero()}, comp_v_{Vec2::Zero()}, comp_a_{Vec2::Zero()};
  // the feedforward ZMP compensator: the plan's current segment and its offset on the reference
  void compensateZmpModel(const LipmPlan& plan, double age, const Vec2& c, const Vec2& v, const Vec2& a,
                          const Vec2& p) noexcept;
  bool segment_valid_{false};
  Vec2 segment_zmp_{Vec2::Zero()}, segment_start_{Vec2::Zero()};
  double segment_t0_{0.0};
  Vec2 zmp_ff_p_{Vec2::Zero()}, zmp_ff_v_{Vec2::Zero()}, zmp_ff_a_{Vec2::Zero()};
  double yaw_start_{0.0};         // mean feet yaw at activate() [rad]
  Vec2 c_stand_{Vec2::Zero()};
  bool have_plan_{false};         // a plan for the current walk is in use
  enum class ComSource : std::uint8_t { kHold, kStart, kPlan, kStop } source_{ComSource::kHold};
  // gait initiation: ZMP at p_shift until t_switch (since the start), then at p_stance
  double t_start_{0.0}, t_switch_{0.0};
  Vec2 c_start_{Vec2::Zero()}, p_shift_{Vec2::Zero()}, p_start_stance_{Vec2::Zero()};
  Vec2 v_start_heading_{Vec2::Zero()};  // the start's velocity command (heading frame) [m/s]
  WalkCommandLimits command_limits_{};
  bool has_command_limits_{false};
  Vec2 c_switch_{Vec2::Zero()}, v_switch_{Vec2::Zero()};
  // support-base planning, with the MPC's last footstep for the swing foot and its plan's DCM offset b
  SupportBaseStepping support_base_;
  Vec3 mpc_target_sole_{Vec3::Zero()};
  double mpc_target_yaw_{0.0};
  FootSide mpc_target_side_{FootSide::kLeft};
  bool have_mpc_target_{false};
  Vec2 dcm_offset_{Vec2::Zero()};
  FootSide dcm_offset_stance_{FootSide::kRight};
  bool have_dcm_offset_{false};
  // stop: one quintic per axis from the reference state to rest
  double t_stop_{0.0};
  std::array<QuinticSegment, 2> stop_{};
};

}  // namespace poise
