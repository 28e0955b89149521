// WalkingReference driven tick by tick with plans from a real LipmMpc posted
// through the PlanMailbox every 10 ms (the CoM follows its reference exactly,
// the swing foot feels the ground when its swing time is up). Asserts: the
// phase sequence standing → starting → single/double support … → stopping →
// standing; the WBC contact flags and force scales (a foot is released only
// at scale 0, loaded from 0 after touchdown, the scales move by at most the
// smoothstep's slope per tick, one contact always at full scale); the MPC
// request (no plan wanted during the gait initiation or the stop, τ within
// [0, T_s], the stance foot holds the ZMP); the CoM reference continuous
// within the initiation and moving at the commanded speed; footsteps landing
// where the plan put them; the walking weight factors blended with the crouch;
// zero heap allocation per tick; config errors.
#define BOOST_TEST_MODULE walking_reference
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "poise/control/walking/walking_reference.hpp"
#include "support/allocation_counter.hpp"

using namespace poise;

namespace {

constexpr double kDt = 1e-3;

struct Rig {
  LipmMpcConfig mpc_config;
  LipmMpc mpc{mpc_config};
  PlanMailbox box{mpc_config.horizon_steps};
  WalkingReferenceConfig config;
  WalkingReference walk{config, box};
  WbcReferences ref;
  ReferenceContext ctx;
  Vec2 v_cmd{0.2, 0.0};
  double yaw_rate_cmd{0.0};
  int tick{0};
  double ground{0.0};  // height of the floor the feet land on [m]
  /// For 30 ms after its touchdown a foot's estimated sole reads this much above
  /// the floor [m]: a heel-first landing rolling flat (default: flat at once).
  double landing_rise{0.0};
  std::array<int, 2> ticks_since_touchdown{{1000, 1000}};
  double lands_early{0.0};  // a swing foot meets the floor this long before its touchdown time [s]

  explicit Rig(const WalkingReferenceConfig& c = WalkingReferenceConfig{}, int num_joints = 0, double mass = 0.0)
      : config(c) {
    ctx.mass = mass;
    ref.p_com = Vec3(0.02, 0.0, 0.85);
    if (num_joints > 0) ref.q_posture = VecX::LinSpaced(num_joints, 0.0, 0.1);
    ctx.p_sole_world = {Vec3(0.0, 0.09, 0.0), Vec3(0.0, -0.09, 0.0)};
    ctx.normal_force = {220.0, 220.0};
    ctx.p_com_world = ref.p_com;
    walk.activate(ctx, ref);
  }

  // One tick: the F/T from the previous output, then (every 10 ms) an MPC
  // solve posted for the next tick, as poise.mpc does between chunks.
  void step() {
    const GaitOutput& g = walk.gait();
    for (int k = 0; k < 2; ++k) {
      const FootGaitState& f = g.feet[k];
      const bool on_ground = !f.swinging || g.time_in_phase >= g.phase_duration - lands_early - 1e-9;
      ctx.normal_force[k] = on_ground ? 220.0 : 0.0;
      ctx.p_sole_world[k] = ref.p_foot[k];
      if (on_ground)  // a swing foot on the ground is landing
        ctx.p_sole_world[k].z() = ground + (f.swinging || ticks_since_touchdown[k] < 30 ? landing_rise : 0.0);
    }
    walk.update(ctx, ref);
    for (int k = 0; k < 2; ++k) ++ticks_since_touchdown[k];
    if (walk.gait().events.touchdown) ticks_since_touchdown[footIndex(walk.gait().events.side)] = 0;
    ctx.p_com_world = ref.p_com;  // perfect CoM tracking
    ctx.v_com_world = ref.v_com;
    ++tick;
    const MpcRequest& r = walk.mpcRequest();
    if (tick % 10 == 0 && r.valid) {
      LipmMpcInput in;
      in.c_com_world = r.c_com_world;
      in.v_com_world = r.v_com_world;
      in.p_stance_world = r.p_stance_world;
      in.stance_yaw = r.stance_yaw;
      in.stance_side = r.stance_side;
      in.time_remaining = r.time_remaining;
      in.v_cmd_heading = v_cmd;
      in.yaw_rate_cmd = yaw_rate_cmd;
      mpc.solve(in);
      box.post(mpc.plan(), r.t_state);
    }
  }
};

// Walks `ticks` ticks and calls landed(target, support, foot) at every
// touchdown ending a single support: the swing's last target, the support
// sole's held pose during that swing, and the landed foot's index.
template <class F>
void forEachLanding(Rig& rig, int ticks, F landed) {
  Vec3 target = Vec3::Zero(), support = Vec3::Zero();
  for (int i = 0; i < ticks; ++i) {
    const GaitOutput& before = rig.walk.gait();
    const bool swinging = before.phase == GaitPhase::kSingleSupport;
    const int sw = footIndex(before.swing_side);
    if (swinging) {
      target = rig.walk.scheduler().swingTrajectory().targetWorld();
      support = before.feet[footIndex(before.stance_side)].reference.p_foot_world;
    }
    rig.step();
    if (rig.walk.gait().events.touchdown && swinging) landed(target, support, sw);
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(contacts_ramps_and_phases_of_a_walk) {
  Rig rig;
  // the scheduler's full load in the WBC's unit (900 N of 1500 N)
  const double full_scale = rig.config.gait.full_normal_force / rig.config.max_normal_force;
  const double max_slope = full_scale * 1.5 / 0.04 * kDt + 1e-9;  // smoothstep: peak 1.5/T per second
  std::array<double, 2> prev_scale{{full_scale, full_scale}};
  std::vector<GaitPhase> phases{GaitPhase::kStanding};
  for (int i = 0; i < 100; ++i) rig.step();
  BOOST_TEST(!rig.walk.mpcRequest().valid);  // standing: no plan wanted
  BOOST_TEST((rig.ref.p_com - Vec3(0.02, 0.0, 0.85)).norm() < 1e-12);
  rig.walk.requestStart(FootSide::kLeft);
  Vec3 p_com_prev = rig.ref.p_com;
  double max_com_jump_start = 0.0;
  bool stop_requested = false;
  int plans_while_starting = 0;
  for (int i = 0; i < 8000; ++i) {
    if (!stop_requested && rig.tick >= 5100) {
      rig.walk.requestStop();
      stop_requested = true;
    }
    rig.step();
    const GaitOutput& g = rig.walk.gait();
    if (g.phase != phases.back()) phases.push_back(g.phase);
    const MpcRequest& r = rig.walk.mpcRequest();
    if (g.phase == GaitPhase::kStarting) {
      max_com_jump_start = std::max(max_com_jump_start, (rig.ref.p_com - p_com_prev).norm());
      if (r.valid) ++plans_while_starting;
      if (r.valid) BOOST_TEST(g.time_to_liftoff <= 0.05 + 1e-9);
    }
    if (r.valid) {
      BOOST_TEST(r.time_remaining >= 0.0);
      BOOST_TEST(r.time_remaining <= 0.4 + 1e-9);
    }
    if (g.phase == GaitPhase::kStopping) BOOST_TEST(!r.valid);
    p_com_prev = rig.ref.p_com;
    int full = 0;
    for (int k = 0; k < 2; ++k) {
      const double s = rig.ref.normal_force_scale[k];
      BOOST_TEST(std::abs(s - prev_scale[k]) <= max_slope);
      if (!rig.ref.in_contact[k]) BOOST_TEST(s == 0.0);
      if (rig.ref.in_contact[k] && std::abs(s - full_scale) < 1e-12) ++full;
      prev_scale[k] = s;
    }
    BOOST_TEST(full >= 1);
    BOOST_TEST((rig.ref.in_contact[0] || rig.ref.in_contact[1]));
    if (g.phase == GaitPhase::kStanding && phases.size() > 2) break;
  }
  // standing → starting → SS → DS → SS → … → stopping → standing
  BOOST_REQUIRE(phases.size() > 6);
  BOOST_TEST((phases[1] == GaitPhase::kStarting));
  BOOST_TEST((phases[2] == GaitPhase::kSingleSupport));
  BOOST_TEST((phases[3] == GaitPhase::kDoubleSupport));
  BOOST_TEST((phases[phases.size() - 2] == GaitPhase::kStopping));
  BOOST_TEST((phases.back() == GaitPhase::kStanding));
  BOOST_TEST(plans_while_starting > 0);          // the MPC takes over T_ds/2 before lift-off
  BOOST_TEST(max_com_jump_start < 0.2 * kDt);    // the initiation is continuous (< 0.2 m/s)
  BOOST_TEST(rig.walk.telemetry().plans_used > 100u);
  // ~5 s of walking at 0.2 m/s from a standing start
  const double x_mid_feet = 0.5 * (rig.ref.p_foot[0].x() + rig.ref.p_foot[1].x());
  BOOST_TEST(x_mid_feet > 0.6);
  BOOST_TEST(x_mid_feet < 1.1);
  // the stop brings the CoM to rest over the feet
  for (int i = 0; i < 1000; ++i) rig.step();
  BOOST_TEST(rig.ref.v_com.norm() < 1e-9);
  BOOST_TEST(std::abs(rig.ref.p_com.x() - (x_mid_feet + 0.02)) < 1e-6);
  BOOST_TEST(std::abs(rig.ref.p_com.y() - 0.5 * (rig.ref.p_foot[0].y() + rig.ref.p_foot[1].y())) < 1e-6);
}

// The gait initiation aims the DCM at the command's periodic gait: the first
// footstep lands ahead of the stance foot and the CoM leaves moving forward.
// Without the start velocity the CoM leaves from rest over the stance foot's
// ZMP in x, and the LIPM puts the first footstep behind it.
BOOST_AUTO_TEST_CASE(the_initiation_aims_at_the_commanded_gait) {
  double first_x[2] = {0.0, 0.0}, v_first_liftoff[2] = {0.0, 0.0};
  for (int run = 0; run < 2; ++run) {
    Rig rig;
    rig.walk.requestStart(FootSide::kLeft, run == 1 ? rig.v_cmd : Vec2::Zero());
    bool lifted = false;
    for (int i = 0; i < 3000; ++i) {
      rig.step();
      const GaitOutput& g = rig.walk.gait();
      if (!lifted && g.phase == GaitPhase::kSingleSupport) {
        lifted = true;
        v_first_liftoff[run] = rig.ref.v_com.x();
      }
      if (g.events.touchdown) {
        first_x[run] = rig.ref.p_foot[0].x() - rig.ref.p_foot[1].x();  // left landed, right stands
        break;
      }
    }
    BOOST_TEST(lifted);
  }
  BOOST_TEST(first_x[0] < 0.0);   // from rest: behind
  BOOST_TEST(first_x[1] > 0.05);  // at 0.2 m/s, T_s 0.4 s: about one step (0.08 m) ahead
  BOOST_TEST(v_first_liftoff[0] < 0.02);
  // the periodic gait's DCM offset b = v T_s/(e^{ωT_s} − 1) = 28 mm: the CoM already moves at lift-off
  // (≈ 60 mm/s; the periodic gait's slowest, at the ZMP switch)
  BOOST_TEST_MESSAGE("first footstep " << first_x[0] << ", " << first_x[1] << " m; v at lift-off "
                                         << v_first_liftoff[0] << ", " << v_first_liftoff[1] << " m/s");
  BOOST_TEST(v_first_liftoff[1] > 0.04);
}

BOOST_AUTO_TEST_CASE(with_command_limits_the_start_aims_at_what_a_start_from_rest_reaches) {
  Rig rig;
  rig.walk.requestStart(FootSide::kLeft, Vec2(1.0, 0.5));
  BOOST_TEST((rig.walk.startVelocity() - Vec2(1.0, 0.5)).norm() == 0.0);  // no limits: as given
  BOOST_TEST(!rig.walk.hasCommandLimits());
  const WalkCommandLimits lim = WalkCommandLimits::fromMpcConfig(rig.mpc_config);
  rig.walk.setCommandLimits(lim);
  WalkCommand want;
  walkStartCommand(lim, WalkCommand{1.0, 0.5, 0.0}, want);
  for (const Vec2& v : {Vec2(1.0, 0.5), Vec2(5.0, -1.0), Vec2(-2.0, 0.0)}) {
    rig.walk.requestStart(FootSide::kLeft, v);
    walkStartCommand(lim, WalkCommand{v.x(), v.y(), 0.0}, want);
    BOOST_TEST(rig.walk.startVelocity().x() == want.forward);
    BOOST_TEST(rig.walk.startVelocity().y() == want.lateral);
    BOOST_TEST(std::abs(rig.walk.startVelocity().x()) <= lim.max_forward_acceleration * lim.step_duration + 1e-12);
  }
  rig.walk.requestStart(FootSide::kLeft, Vec2(std::nan(""), 0.1));
  BOOST_TEST(rig.walk.startVelocity().norm() == 0.0);
  WalkCommandLimits bad = lim;
  bad.step_duration = -1.0;
  BOOST_CHECK_THROW(rig.walk.setCommandLimits(bad), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(footsteps_land_where_the_plan_puts_them) {
  Rig rig;
  rig.walk.requestStart(FootSide::kLeft);
  int checked = 0;
  forEachLanding(rig, 4000, [&](const Vec3& planned, const Vec3&, int sw) {
    // the landed sole is the swing target, i.e. the plan's footstep minus the ZMP offset
    BOOST_TEST((rig.ref.p_foot[sw] - planned).head<2>().norm() < 1e-9);
    ++checked;
  });
  BOOST_TEST(checked >= 8);
}

// The swing target sits swing_target_depth below the support sole, plus
// swing_depth_per_step_length per metre of step beyond swing_depth_step_length.
BOOST_AUTO_TEST_CASE(longer_steps_land_deeper) {
  WalkingReferenceConfig c;
  c.swing_target_depth = 0.005;
  c.swing_depth_per_step_length = 0.04;
  c.swing_depth_step_length = 0.07;
  Rig rig(c);
  rig.walk.requestStart(FootSide::kLeft);
  int short_steps = 0, long_steps = 0;
  forEachLanding(rig, 4000, [&](const Vec3& planned, const Vec3& support, int) {
    const double step = std::abs(planned.x() - support.x());  // heading 0: along x
    const double excess = std::max(0.0, step - c.swing_depth_step_length);
    BOOST_TEST(support.z() - planned.z() == c.swing_target_depth + c.swing_depth_per_step_length * excess,
               boost::test_tools::tolerance(1e-9));
    ++(excess > 0.0 ? long_steps : short_steps);
  });
  BOOST_TEST(short_steps >= 1);
  BOOST_TEST(long_steps >= 4);
}

// The depth is measured from the support sole as estimated during the swing,
// not from the pose held since its touchdown: a foot that lands heel first
// reads ~7 mm high until it has rolled flat, and a target under that height
// would sit above the floor.
BOOST_AUTO_TEST_CASE(swing_targets_sit_below_the_support_sole_as_it_is_not_as_it_landed) {
  WalkingReferenceConfig c;
  c.swing_target_depth = 0.002;
  Rig rig(c);
  rig.landing_rise = 0.007;
  rig.walk.requestStart(FootSide::kLeft);
  int landings = 0;
  forEachLanding(rig, 4000, [&](const Vec3& planned, const Vec3& support, int) {
    if (++landings == 1) return;  // the first swing's support stood from the start, flat
    BOOST_TEST(support.z() == rig.ground + 0.007, boost::test_tools::tolerance(1e-12));  // held as it landed
    BOOST_TEST(planned.z() == rig.ground - c.swing_target_depth, boost::test_tools::tolerance(1e-12));
  });
  BOOST_TEST(landings >= 6);
}

// A touchdown within the scheduler's on_schedule_window keeps the schedule: the
// double support is longer by the advance, and the MPC's stance moves to the
// landed foot in the middle of the planned double support, T_ss + T_ds/2 after
// the lift-off, as if the foot had landed at T_ss.
BOOST_AUTO_TEST_CASE(an_on_schedule_touchdown_keeps_the_zmp_switch_of_the_planned_double_support) {
  WalkingReferenceConfig c;
  c.gait.min_touchdown_fraction = 1.0;
  c.gait.on_schedule_window = 0.03;
  Rig rig(c);
  rig.lands_early = 0.015;
  rig.walk.requestStart(FootSide::kLeft);
  const double t_ss = c.gait.single_support_duration, t_ds = c.gait.double_support_duration;
  double t_liftoff = -1.0;
  int double_supports = 0, checked = 0;
  for (int i = 0; i < 4000; ++i) {
    rig.step();
    const GaitOutput& g = rig.walk.gait();
    const MpcRequest& r = rig.walk.mpcRequest();
    if (g.events.liftoff) {
      if (t_liftoff >= 0.0) BOOST_TEST(std::fabs(rig.walk.time() - t_liftoff - (t_ss + t_ds)) < 1.5e-3);
      t_liftoff = rig.walk.time();
    }
    if (g.phase != GaitPhase::kDoubleSupport || t_liftoff < 0.0) continue;
    if (g.events.touchdown) {
      ++double_supports;
      BOOST_TEST((g.touchdown_advance > 0.01 && g.touchdown_advance < 0.016), g.touchdown_advance);  // less the detector's dwell
    }
    // where the ZMP switch lies, seen from the lift-off that began the step
    const double t_step = rig.walk.time() - t_liftoff;
    if (r.valid && r.stance_side != g.stance_side) {  // still on the trailing foot
      BOOST_TEST(std::fabs(t_step + r.time_remaining - (t_ss + 0.5 * t_ds)) < 1.5e-3);
      ++checked;
    } else if (r.valid) {
      BOOST_TEST(t_step >= t_ss + 0.5 * t_ds - 1.5e-3);
    }
  }
  BOOST_TEST(double_supports >= 6);
  BOOST_TEST(checked > 6 * 50);  // the advance (~15 ms) plus T_ds/2 of every double support
}

// The walking crouch: the CoM-height reference goes down by walking_com_lowering
// during the start's weight shift (the posture reference with it, in
// proportion), smoothly, follows the height of the support feet, and comes
// back up over the stop.
BOOST_AUTO_TEST_CASE(crouch_and_ground_following_of_the_com_height) {
  WalkingReferenceConfig c;
  c.walking_com_lowering = 0.04;
  c.posture_offset_walking = VecX::Zero(6);
  c.posture_offset_walking[3] = 0.33;  // a knee
  c.posture_offset_walking[2] = -0.165;
  Rig rig(c, 6);
  const VecX q_stand = rig.ref.q_posture;
  for (int i = 0; i < 100; ++i) rig.step();
  BOOST_TEST(std::fabs(rig.ref.p_com.z() - 0.85) < 1e-12);  // standing: untouched
  BOOST_TEST((rig.ref.q_posture - q_stand).norm() < 1e-12);
  rig.walk.requestStart(FootSide::kRight);
  double z_prev = rig.ref.p_com.z(), max_dz = 0.0;
  const int shift_ticks = static_cast<int>(c.gait.start_shift_duration / kDt);
  for (int i = 0; i < shift_ticks + 200; ++i) {
    rig.step();
    max_dz = std::max(max_dz, std::fabs(rig.ref.p_com.z() - z_prev));
    z_prev = rig.ref.p_com.z();
  }
  BOOST_TEST(std::fabs(rig.ref.p_com.z() - 0.81) < 1e-6);
  BOOST_TEST(std::fabs(rig.ref.v_com.z()) < 1e-6);
  BOOST_TEST((rig.ref.q_posture - (q_stand + c.posture_offset_walking)).norm() < 1e-9);
  // a quintic of 40 mm over 0.5 s peaks at 1.875 × 40 / 0.5 mm/s: 0.15 mm per tick
  BOOST_TEST(max_dz < 1.6e-4);
  // the floor 10 mm higher from here: the CoM height follows the landed feet
  rig.ground = 0.01;
  for (int i = 0; i < 4000; ++i) rig.step();
  BOOST_TEST(std::fabs(rig.ref.p_com.z() - 0.82) < 5e-4);
  rig.walk.requestStop();
  for (int i = 0; i < 3000 && rig.walk.gait().phase != GaitPhase::kStanding; ++i) rig.step();
  for (int i = 0; i < static_cast<int>(c.stop_duration / kDt) + 100; ++i) rig.step();
  BOOST_TEST(static_cast<int>(rig.walk.gait().phase) == static_cast<int>(GaitPhase::kStanding));
  BOOST_TEST(std::fabs(rig.ref.p_com.z() - 0.86) < 5e-4);  // standing height above the raised floor
  BOOST_TEST((rig.ref.q_posture - q_stand).norm() < 1e-9);
}

// The walking torso / posture weight factors: 1 while standing, blended to the
// configured values with the crouch over the start (monotonic, at most the
// quintic's slope per tick), held while walking, back to 1 over the stop.
BOOST_AUTO_TEST_CASE(walking_weight_scales_blend_in_over_the_start_and_out_over_the_stop) {
  WalkingReferenceConfig c;
  c.walking_torso_weight_scale = 0.05;
  c.walking_posture_weight_scale = 0.01;
  c.walking_com_weight_scale = 3.0;
  Rig rig(c);
  for (int i = 0; i < 100; ++i) rig.step();
  BOOST_TEST(rig.ref.com_weight_scale == 1.0);
  BOOST_TEST(rig.ref.torso_weight_scale == 1.0);
  BOOST_TEST(rig.ref.posture_weight_scale == 1.0);
  rig.walk.requestStart(FootSide::kRight);
  const int shift_ticks = static_cast<int>(c.gait.start_shift_duration / kDt);
  double prev = 1.0, max_step = 0.0;
  bool monotonic = true;
  for (int i = 0; i < shift_ticks + 10; ++i) {
    rig.step();
    const double s = rig.ref.posture_weight_scale;
    monotonic = monotonic && s <= prev + 1e-15;
    max_step = std::max(max_step, prev - s);
    prev = s;
    // both factors follow the same progress: (1 − scale) / (1 − walking scale) agree
    BOOST_TEST(std::fabs((1.0 - rig.ref.torso_weight_scale) / 0.95 - (1.0 - s) / 0.99) < 1e-12);
    BOOST_TEST(std::fabs((rig.ref.com_weight_scale - 1.0) / 2.0 - (1.0 - s) / 0.99) < 1e-12);
  }
  BOOST_TEST(monotonic);
  BOOST_TEST(max_step < 1.875 * 0.99 / shift_ticks + 1e-9);  // a quintic 0 → 1 peaks at 1.875 / T
  for (int i = 0; i < 2000; ++i) rig.step();  // walking
  BOOST_TEST(std::fabs(rig.ref.torso_weight_scale - 0.05) < 1e-12);
  BOOST_TEST(std::fabs(rig.ref.posture_weight_scale - 0.01) < 1e-12);
  BOOST_TEST(std::fabs(rig.ref.com_weight_scale - 3.0) < 1e-12);
  rig.walk.requestStop();
  for (int i = 0; i < 3000 && rig.walk.gait().phase != GaitPhase::kStanding; ++i) rig.step();
  for (int i = 0; i < static_cast<int>(c.stop_duration / kDt) + 100; ++i) rig.step();
  BOOST_TEST(std::fabs(rig.ref.torso_weight_scale - 1.0) < 1e-9);
  BOOST_TEST(std::fabs(rig.ref.posture_weight_scale - 1.0) < 1e-9);
  BOOST_TEST(std::fabs(rig.ref.com_weight_scale - 1.0) < 1e-9);
}

// The walking CoM gain factors act along the feet's heading (sagittal) and
// across it (lateral), not along the world axes: while turning, S = R_z(ψ)
// diag(sagittal, lateral, 1) R_z(ψ)ᵀ with ψ the feet's mean yaw; identity
// standing, blended with the crouch's progress like the weight factors.
BOOST_AUTO_TEST_CASE(walking_com_gain_scales_act_along_and_across_the_heading) {
  WalkingReferenceConfig c;
  c.walking_com_kp_scale_sagittal = 0.25;
  c.walking_com_kd_scale_sagittal = 0.3;
  c.walking_com_kp_scale_lateral = 0.5;
  c.walking_com_kd_scale_lateral = 0.6;
  Rig rig(c);
  rig.yaw_rate_cmd = 0.4;
  for (int i = 0; i < 100; ++i) rig.step();
  BOOST_TEST((rig.ref.com_kp_scale - Mat3::Identity()).norm() == 0.0);
  BOOST_TEST((rig.ref.com_kd_scale - Mat3::Identity()).norm() == 0.0);
  rig.walk.requestStart(FootSide::kRight);
  double max_err = 0.0, max_yaw = 0.0, mid_blend_kp = 0.0;  // yaw: the feet's heading [rad]
  const int shift_ticks = static_cast<int>(c.gait.start_shift_duration / kDt);
  for (int i = 0; i < 4000; ++i) {
    rig.step();
    const auto& f = rig.walk.gait().feet;
    const double yaw = f[0].reference.yaw_foot + 0.5 * std::remainder(f[1].reference.yaw_foot - f[0].reference.yaw_foot, 2.0 * M_PI);
    const Mat3 R = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
    const Mat3 kp_heading = R.transpose() * rig.ref.com_kp_scale * R;
    const Mat3 kd_heading = R.transpose() * rig.ref.com_kd_scale * R;
    // progress s from the posture-free factor: kp = 1 + s (0.25 − 1)
    const double s = (1.0 - kp_heading(0, 0)) / 0.75;
    if (i == shift_ticks / 2) mid_blend_kp = kp_heading(0, 0);
    const Vec3 kp_expect(1.0 - 0.75 * s, 1.0 - 0.5 * s, 1.0), kd_expect(1.0 - 0.7 * s, 1.0 - 0.4 * s, 1.0);
    max_err = std::max({max_err, (kp_heading - Mat3(kp_expect.asDiagonal())).norm(),
                        (kd_heading - Mat3(kd_expect.asDiagonal())).norm()});
    max_yaw = std::max(max_yaw, std::fabs(yaw));
  }
  BOOST_TEST(max_err < 1e-12);
  BOOST_TEST(max_yaw > 0.05);  // the heading turned: world-axis factors would fail above
  BOOST_TEST(std::fabs(rig.ref.com_kp_scale(0, 1)) > 5e-3);
  BOOST_TEST(mid_blend_kp > 0.26);
  BOOST_TEST(mid_blend_kp < 0.99);
  const auto& f = rig.walk.gait().feet;
  const double yaw = f[0].reference.yaw_foot + 0.5 * std::remainder(f[1].reference.yaw_foot - f[0].reference.yaw_foot, 2.0 * M_PI);
  const Mat3 R = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  BOOST_TEST(std::fabs((R.transpose() * rig.ref.com_kp_scale * R)(0, 0) - 0.25) < 1e-12);
  BOOST_TEST(std::fabs((R.transpose() * rig.ref.com_kd_scale * R)(1, 1) - 0.6) < 1e-12);
  rig.walk.requestStop();
  for (int i = 0; i < 3000 && rig.walk.gait().phase != GaitPhase::kStanding; ++i) rig.step();
  for (int i = 0; i < static_cast<int>(c.stop_duration / kDt) + 100; ++i) rig.step();
  BOOST_TEST((rig.ref.com_kp_scale - Mat3::Identity()).norm() < 1e-9);
  BOOST_TEST((rig.ref.com_kd_scale - Mat3::Identity()).norm() < 1e-9);
}

namespace {
// The message activate() throws for a controller posture of 6 joints ("" if none).
std::string activationError(const WalkingReferenceConfig& c) {
  PlanMailbox box(10);
  WalkingReference w(c, box);
  WbcReferences ref;
  ref.q_posture = VecX::Zero(6);
  ReferenceContext ctx;
  try {
    w.activate(ctx, ref);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

BOOST_AUTO_TEST_CASE(a_posture_offset_of_the_wrong_size_is_refused_at_activation) {
  WalkingReferenceConfig c;
  c.walking_com_lowering = 0.04;
  c.posture_offset_walking = VecX::Zero(5);
  BOOST_TEST(activationError(c).find("posture_offset_walking has 5 entries") != std::string::npos);
  PlanMailbox box(10);
  c.posture_offset_walking = VecX::Constant(6, 1.5);
  BOOST_CHECK_THROW(WalkingReference(c, box), std::invalid_argument);  // |offset| > 1 rad
}

// Arm swing: the posture reference is the standing one plus lead × arm_swing,
// its velocity lead_rate × arm_swing, with lead the right foot's reference
// ahead of the left's (walking straight along x here); nothing while standing.
BOOST_AUTO_TEST_CASE(arm_swing_follows_the_right_feet_lead) {
  WalkingReferenceConfig c;
  c.arm_swing = VecX::Zero(6);
  c.arm_swing[4] = -1.5;  // "left shoulder": forward as the right foot leads
  c.arm_swing[5] = 1.5;
  Rig rig(c, 6);
  rig.ref.v_posture = VecX::Zero(6);
  const VecX q_stand = rig.ref.q_posture;
  for (int i = 0; i < 100; ++i) rig.step();
  BOOST_TEST((rig.ref.q_posture - q_stand).norm() < 1e-12);
  BOOST_TEST(rig.ref.v_posture.norm() < 1e-12);
  rig.walk.requestStart(FootSide::kLeft);
  double max_lead = 0.0, max_rate = 0.0;
  for (int i = 0; i < 3000; ++i) {
    rig.step();
    const double lead = rig.ref.p_foot[1].x() - rig.ref.p_foot[0].x();
    const double rate = rig.ref.v_foot[1].x() - rig.ref.v_foot[0].x();
    BOOST_TEST((rig.ref.q_posture - (q_stand + lead * c.arm_swing)).norm() < 1e-9);
    BOOST_TEST((rig.ref.v_posture - rate * c.arm_swing).norm() < 1e-9);
    max_lead = std::max(max_lead, std::fabs(lead));
    max_rate = std::max(max_rate, std::fabs(rate));
  }
  BOOST_TEST(max_lead > 0.05);  // 0.2 m/s, 0.4 s steps: the feet pass each other by ± one step
  BOOST_TEST(max_rate > 0.3);
  BOOST_TEST(rig.ref.q_posture[0] == q_stand[0]);  // joints without swing keep the standing posture
}

BOOST_AUTO_TEST_CASE(an_arm_swing_of_the_wrong_size_is_refused) {
  WalkingReferenceConfig c;
  c.arm_swing = VecX::Zero(5);
  BOOST_TEST(activationError(c).find("arm_swing has 5 entries") != std::string::npos);
  PlanMailbox box(10);
  c.arm_swing = VecX::Constant(5, 6.0);
  BOOST_CHECK_THROW(WalkingReference(c, box), std::invalid_argument);  // |gain| > 5 rad/m
  c.arm_swing = VecX::Zero(5);
  c.posture_offset_walking = VecX::Zero(6);
  BOOST_CHECK_THROW(WalkingReference(c, box), std::invalid_argument);  // sizes disagree
}

BOOST_AUTO_TEST_CASE(no_allocation_per_tick) {
  WalkingReferenceConfig c;  // with the crouch's posture offset (a vector expression per tick)
  c.walking_com_lowering = 0.04;
  c.posture_offset_walking = VecX::Constant(6, 0.1);
  c.angular_momentum_compensation = 1.0;  // and the multi-body ZMP compensation
  c.arm_swing = VecX::Constant(6, 0.5);    // and the arm swing
  Rig rig(c, 6);
  rig.ref.v_posture = VecX::Zero(6);
  rig.ctx.mass = 45.0;
  rig.ctx.l_dot_com_world = Vec3(3.0, -20.0, 1.0);
  rig.walk.requestStart(FootSide::kRight);
  for (int i = 0; i < 200; ++i) rig.step();
  const long before = test::heapAllocations();
  for (int i = 0; i < 3000; ++i) rig.step();  // update + MPC solve + post + fetch
  BOOST_TEST(test::heapAllocations() == before);
  BOOST_TEST(rig.walk.telemetry().step_index > 4);
}

// Support-base planning composes with the MPC: a CoM velocity jump in single support (a push, the CoM then
// following its reference again) leaves the capture point where the MPC's footstep (within L_max) cannot catch
// it; with walking.support_base the swing is re-planned and lands beyond L_max, the CoM reference follows the
// estimate meanwhile (the MPC's request is the estimate), the walk goes on, and nothing allocates.
BOOST_AUTO_TEST_CASE(a_push_the_mpcs_footstep_cannot_catch_is_caught_by_support_base_planning) {
  for (const bool enabled : {false, true}) {
    WalkingReferenceConfig c;
    c.support_base.enabled = enabled;
    c.support_base.planner.max_step_length = 0.45;
    Rig rig(c, 0, 45.0);
    rig.walk.requestStart(FootSide::kLeft);
    // walk to the middle of a single support after a few steps
    while (!(rig.walk.telemetry().step_index >= 4 && rig.walk.gait().phase == GaitPhase::kSingleSupport &&
             rig.walk.gait().time_in_phase > 0.1))
      rig.step();
    const FootSide swing = rig.walk.gait().swing_side;
    const int st = footIndex(otherSide(swing));
    const double x_stance = rig.ref.p_foot[st].x();
    const long steps_before = rig.walk.telemetry().step_index;
    const long allocations = test::heapAllocations();
    rig.ctx.v_com_world.x() += 0.8;  // the push: 0.8 m/s more, as the estimator sees it
    bool followed = false;
    while (rig.walk.telemetry().step_index == steps_before) {
      rig.step();
      // the CoM moves with its reference's acceleration (step() holds it on the reference's state)
      rig.ctx.p_com_world += kDt * rig.ref.v_com;
      rig.ctx.v_com_world += kDt * rig.ref.a_com;
      if (rig.walk.supportBase().active) {
        followed |= std::abs(rig.walk.mpcRequest().c_ref_world.x() - rig.walk.mpcRequest().c_com_world.x()) < 1e-12;
      }
    }
    BOOST_TEST(test::heapAllocations() == allocations);
    const double step = rig.ref.p_foot[footIndex(swing)].x() - x_stance;
    if (enabled) {
      BOOST_TEST(rig.walk.supportBase().steps >= 1);
      BOOST_TEST(followed);
      BOOST_TEST(step > rig.mpc_config.max_step_length + 0.02, "step " << step);
      BOOST_TEST(step <= 0.45 + 1e-9);
    } else {
      BOOST_TEST(rig.walk.supportBase().steps == 0);
      BOOST_TEST(step <= rig.mpc_config.max_step_length + 1e-9, "step " << step);
    }
    for (int i = 0; i < 1000; ++i) rig.step();  // the walk goes on
    BOOST_TEST(rig.walk.telemetry().step_index >= steps_before + 3);
    BOOST_TEST(rig.ref.p_com.allFinite());
  }
}

namespace {
// The constructor refuses `c` with a message naming `field` and the `expected` range.
void expectRefused(const WalkingReferenceConfig& c, const std::string& field, const std::string& expected) {
  PlanMailbox box(10);
  try {
    WalkingReference w(c, box);
    BOOST_ERROR("no throw for " + field);
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find(field) != std::string::npos, e.what());
    BOOST_TEST(std::string(e.what()).find(expected) != std::string::npos, e.what());
  }
}
}  // namespace

BOOST_AUTO_TEST_CASE(config_errors_name_the_field) {
  PlanMailbox box(10);
  WalkingReferenceConfig c;
  c.z_com = -1.0;
  try {
    WalkingReference w(c, box);
    BOOST_FAIL("no throw");
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find("z_com") != std::string::npos);
  }
  c = WalkingReferenceConfig{};
  c.gait.double_support_duration = 0.0;
  BOOST_CHECK_THROW(WalkingReference(c, box), std::invalid_argument);
  c = WalkingReferenceConfig{};
  c.stop_duration = 0.0;
  BOOST_CHECK_THROW(WalkingReference(c, box), std::invalid_argument);
  for (int field = 0; field < 2; ++field) {
    c = WalkingReferenceConfig{};
    (field == 0 ? c.swing_depth_per_step_length : c.swing_depth_step_length) = -0.1;
    const std::string name = field == 0 ? "swing_depth_per_step_length" : "swing_depth_step_length";
    expectRefused(c, name + " = -0.1", "");
  }
  for (double bad : {0.5, 11.0, std::nan("")}) {
    c = WalkingReferenceConfig{};
    c.walking_com_weight_scale = bad;
    expectRefused(c, "walking_com_weight_scale", "[1, 10]");
  }
  for (double bad : {0.0, 1.5, std::nan("")}) {
    c = WalkingReferenceConfig{};
    c.walking_torso_weight_scale = bad;
    expectRefused(c, "walking_torso_weight_scale", "(0, 1]");
    c = WalkingReferenceConfig{};
    c.walking_posture_weight_scale = bad;
    expectRefused(c, "walking_posture_weight_scale", "(0, 1]");
  }
  for (double bad : {0.0, 4.5, std::nan("")}) {
    const char* names[] = {"walking_com_kp_scale_sagittal", "walking_com_kd_scale_sagittal",
                           "walking_com_kp_scale_lateral", "walking_com_kd_scale_lateral"};
    for (int field = 0; field < 4; ++field) {
      c = WalkingReferenceConfig{};
      double* fields[] = {&c.walking_com_kp_scale_sagittal, &c.walking_com_kd_scale_sagittal,
                          &c.walking_com_kp_scale_lateral, &c.walking_com_kd_scale_lateral};
      *fields[field] = bad;
      expectRefused(c, names[field], "(0, 4]");
    }
  }
}

// Multi-body ZMP compensation: a 3 Hz L̇_y (the swing leg's) moves the CoM
// reference by the double integral of −L̇_y/(m h), a constant L̇_x (a slow hip
// strategy) does not move it, the input is clipped, and gain 0 leaves the
// reference untouched.
BOOST_AUTO_TEST_CASE(angular_momentum_compensation_follows_the_fast_part_only) {
  WalkingReferenceConfig c;
  c.angular_momentum_compensation = 1.0;
  c.compensation_cutoff_frequency = 0.5;
  c.compensation_max_acceleration = 5.0;
  Rig plain, comp(c);
  const double mass = 45.0, h = 0.85, W = 2.0 * M_PI * 3.0, A = 40.0, Lx = 20.0;  // [kg, m, rad/s, N·m, N·m]
  plain.ctx.mass = comp.ctx.mass = mass;
  double dx_amp = 0.0, corr = 0.0, da_amp = 0.0;
  for (int i = 0; i < 8000; ++i) {
    const double t = i * kDt;
    const Vec3 ld(Lx, A * std::sin(W * t), 0.0);
    plain.ctx.l_dot_com_world = comp.ctx.l_dot_com_world = ld;
    plain.step();
    comp.step();
    const double dx = comp.ref.p_com.x() - plain.ref.p_com.x();
    const double u = -ld.y() / (mass * h);
    if (t > 6.0) {
      dx_amp = std::max(dx_amp, std::fabs(dx));
      da_amp = std::max(da_amp, std::fabs(comp.ref.a_com.x() - plain.ref.a_com.x()));
      corr += dx * u;
    }
  }
  // 3 Hz is well above the 0.5 Hz cut-off: |δx| ≈ (A/(m h))/Ω² (within the filter's 4 % phase-band loss)
  const double expected = A / (mass * h) / (W * W);
  BOOST_TEST(dx_amp > 0.9 * expected);
  BOOST_TEST(dx_amp < 1.05 * expected);
  BOOST_TEST(corr < 0.0);  // δẍ ≈ u: the offset is in anti-phase with u
  BOOST_TEST(da_amp > 0.9 * A / (mass * h));
  // the constant L̇_x: a DC response would be Lx/(m h ω_c²) = 53 mm; the high-pass removes it
  BOOST_TEST(std::fabs(comp.ref.p_com.y() - plain.ref.p_com.y()) < 1e-3);
  BOOST_TEST((comp.ref.p_com.z() - plain.ref.p_com.z()) == 0.0);
  // the MPC still starts from the LIPM reference, not the wiggle
  BOOST_TEST((comp.walk.mpcRequest().c_ref_world - plain.walk.mpcRequest().c_ref_world).norm() == 0.0);

  // clipping: 100× the moment moves the CoM no more than the clip allows
  WalkingReferenceConfig cc = c;
  cc.compensation_max_acceleration = 0.5;
  Rig clipped(cc), base;
  clipped.ctx.mass = base.ctx.mass = mass;
  double clip_amp = 0.0;
  for (int i = 0; i < 6000; ++i) {
    const Vec3 ld(0.0, 100.0 * A * std::sin(W * i * kDt), 0.0);
    clipped.ctx.l_dot_com_world = base.ctx.l_dot_com_world = ld;
    clipped.step();
    base.step();
    if (i > 4000) clip_amp = std::max(clip_amp, std::fabs(clipped.ref.p_com.x() - base.ref.p_com.x()));
  }
  BOOST_TEST(clip_amp > 0.0);
  BOOST_TEST(clip_amp < 1.3 * 0.5 / (W * W));  // a square wave of ±0.5 m/s² (its fundamental is 4/π of it)

  // gain 0 (the default): the CoM reference ignores L̇
  BOOST_TEST(std::fabs(base.ref.p_com.x() - Rig().ref.p_com.x()) < 1e-12);

  WalkingReferenceConfig bad;
  bad.angular_momentum_compensation = 1.5;
  BOOST_CHECK_THROW(bad.validate(), std::invalid_argument);
  bad = WalkingReferenceConfig{};
  bad.compensation_cutoff_frequency = 0.0;
  BOOST_CHECK_THROW(bad.validate(), std::invalid_argument);
  bad = WalkingReferenceConfig{};
  bad.compensation_max_acceleration = -1.0;
  try {
    bad.validate();
    BOOST_FAIL("no throw");
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find("compensation_max_acceleration = -1") != std::string::npos);
  }
}
