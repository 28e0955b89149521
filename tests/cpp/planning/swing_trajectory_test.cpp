// SwingTrajectory: the quintic segments' boundary conditions; the swing's
// analytic velocity and acceleration against central finite differences of
// its position (and velocity), continuity at the apex join; lift-off at rest,
// apex height reached with zero vertical velocity, touchdown at the target at
// rest (or at the configured descent speed); yaw the short way round; the late
// descent (bounded speed and acceleration, C¹ at T, holds at the configured
// depth); re-targeting keeps p, v, a continuous and lands on the new target,
// also with MPC-rate updates; the horizontal motion finishing before T
// (horizontal_finish_phase); refused inputs; configuration errors naming the
// field; zero allocations.
#define BOOST_TEST_MODULE swing_trajectory
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "poise/planning/swing_trajectory.hpp"
#include "support/allocation_counter.hpp"

using namespace poise;

namespace {

constexpr double kPi = 3.14159265358979323846;

SwingSample at(const SwingTrajectory& s, double t) {
  SwingSample out;
  s.sample(t, out);
  return out;
}

// Central differences of p (→ v) and v (→ a) at t, step h, vs the analytic
// values; returns the largest error of (v, a) relative to scale.
struct FdError {
  double v{0.0}, a{0.0}, yaw_rate{0.0}, yaw_acc{0.0};
};
FdError fdError(const SwingTrajectory& s, double t, double h) {
  const SwingSample m = at(s, t - h), c = at(s, t), p = at(s, t + h);
  FdError e;
  e.v = ((p.p_foot_world - m.p_foot_world) / (2 * h) - c.v_foot_world).cwiseAbs().maxCoeff();
  e.a = ((p.v_foot_world - m.v_foot_world) / (2 * h) - c.a_foot_world).cwiseAbs().maxCoeff();
  e.yaw_rate = std::abs((p.yaw_foot - m.yaw_foot) / (2 * h) - c.yaw_rate_foot);
  e.yaw_acc = std::abs((p.yaw_rate_foot - m.yaw_rate_foot) / (2 * h) - c.yaw_acceleration_foot);
  return e;
}

bool messageNames(const std::invalid_argument& e, const std::string& field) {
  return std::string(e.what()).find(field) != std::string::npos;
}

}  // namespace

BOOST_AUTO_TEST_CASE(quintic_segment_matches_both_boundary_states) {
  QuinticSegment q;
  q.fit(0.7, 0.23, 0.1, -0.4, 3.0, -0.05, 0.8, -2.0);
  double p, v, a;
  q.eval(0.7, p, v, a);
  BOOST_TEST(std::abs(p - 0.1) < 1e-12);
  BOOST_TEST(std::abs(v + 0.4) < 1e-12);
  BOOST_TEST(std::abs(a - 3.0) < 1e-12);
  q.eval(0.93, p, v, a);
  BOOST_TEST(std::abs(p + 0.05) < 1e-12);
  BOOST_TEST(std::abs(v - 0.8) < 1e-10);
  BOOST_TEST(std::abs(a + 2.0) < 1e-8);
  // derivatives consistent inside (central differences)
  const double h = 1e-5;
  double pm, vm, am, pp, vp, ap;
  q.eval(0.8 - h, pm, vm, am);
  q.eval(0.8, p, v, a);
  q.eval(0.8 + h, pp, vp, ap);
  BOOST_TEST(std::abs((pp - pm) / (2 * h) - v) < 1e-7);
  BOOST_TEST(std::abs((vp - vm) / (2 * h) - a) < 1e-5);
  // clamped outside the interval
  q.eval(2.0, pp, vp, ap);
  BOOST_TEST(std::abs(pp + 0.05) < 1e-12);
}

BOOST_AUTO_TEST_CASE(swing_ends_at_rest_on_the_target_after_reaching_the_apex) {
  SwingTrajectoryConfig cfg;
  cfg.apex_height = 0.07;
  SwingTrajectory s(cfg);
  const Vec3 p0(0.05, 0.09, 0.0), p1(0.30, 0.12, 0.03);  // a 3 cm step up
  BOOST_TEST(s.start(p0, 0.1, p1, 0.4, 0.3));
  const SwingSample lo = at(s, 0.0), td = at(s, 0.3);
  BOOST_TEST((lo.p_foot_world - p0).norm() < 1e-12);
  BOOST_TEST(lo.v_foot_world.norm() < 1e-12);           // lift-off at rest
  BOOST_TEST(lo.a_foot_world.norm() < 1e-12);
  BOOST_TEST((td.p_foot_world - p1).norm() < 1e-10);     // lands on the target
  BOOST_TEST(td.v_foot_world.norm() < 1e-9);             // zero touchdown velocity (tangent and normal)
  BOOST_TEST(td.a_foot_world.head<2>().norm() < 1e-7);
  BOOST_TEST(std::abs(td.yaw_foot - 0.4) < 1e-12);
  BOOST_TEST(std::abs(td.yaw_rate_foot) < 1e-9);
  // apex: z_apex = max(z0, z1) + h at t_a = 0.5 T, zero vertical velocity, the maximum
  const double z_apex = 0.03 + 0.07;
  BOOST_TEST(std::abs(s.apexHeight() - z_apex) < 1e-12);
  const SwingSample ap = at(s, 0.15);
  BOOST_TEST(std::abs(ap.p_foot_world.z() - z_apex) < 1e-12);
  BOOST_TEST(std::abs(ap.v_foot_world.z()) < 1e-9);
  double z_max = -1.0;
  for (int i = 0; i <= 300; ++i) z_max = std::max(z_max, at(s, i * 1e-3).p_foot_world.z());
  BOOST_TEST(std::abs(z_max - z_apex) < 1e-12);
  // the foot rises then descends monotonically (no undershoot below the target before T)
  for (int i = 1; i <= 300; ++i) {
    const double z = at(s, i * 1e-3).p_foot_world.z(), z_prev = at(s, (i - 1) * 1e-3).p_foot_world.z();
    if (i <= 150) BOOST_TEST(z >= z_prev - 1e-12);
    else BOOST_TEST(z <= z_prev + 1e-12);
    BOOST_TEST(z >= p0.z() - 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(swing_derivatives_match_finite_differences_and_are_continuous_at_the_apex) {
  SwingTrajectory s;
  BOOST_TEST(s.start(Vec3(0.0, -0.09, 0.0), 0.0, Vec3(0.22, -0.07, 0.0), 0.25, 0.32));
  // peak |v| ≈ 1.5 m/s, |a| ≈ 15 m/s²: errors below ~1e-5 of those
  const double h = 1e-5;
  for (int i = 1; i < 320; ++i) {
    const FdError e = fdError(s, i * 1e-3, h);
    BOOST_TEST(e.v < 1e-6);
    // the apex join is C², not C³: the jerk flips sign there (±60 Δ/h³), which
    // a central difference of v straddling it sees as an O(h) error
    if (std::abs(i * 1e-3 - s.apexTime()) > h) BOOST_TEST(e.a < 1e-4);
    BOOST_TEST(e.yaw_rate < 1e-6);
    BOOST_TEST(e.yaw_acc < 1e-4);
  }
  // the two vertical quintics join with equal p, v, a (C²)
  const double ta = s.apexTime(), d = 1e-11;
  const SwingSample below = at(s, ta - d), above = at(s, ta + d);
  BOOST_TEST(std::abs(below.p_foot_world.z() - above.p_foot_world.z()) < 1e-12);
  BOOST_TEST(std::abs(below.v_foot_world.z() - above.v_foot_world.z()) < 1e-9);
  BOOST_TEST(std::abs(below.a_foot_world.z() - above.a_foot_world.z()) < 1e-6);
  // bounded acceleration: a rest-to-rest quintic peaks at 5.77 Δ/h²
  double a_max = 0.0;
  for (int i = 0; i <= 320; ++i) a_max = std::max(a_max, std::abs(at(s, i * 1e-3).a_foot_world.z()));
  const double bound = 5.78 * 0.06 / (0.16 * 0.16);
  BOOST_TEST(a_max <= bound);
  BOOST_TEST(a_max > 0.9 * bound);  // and the formula is the right one (not a loose bound)
}

BOOST_AUTO_TEST_CASE(yaw_turns_the_short_way_round) {
  SwingTrajectory s;
  BOOST_TEST(s.start(Vec3::Zero(), 3.0, Vec3(0.1, 0.0, 0.0), -3.0, 0.3));
  const double expected = 3.0 + (2.0 * kPi - 6.0);  // +0.283 rad through ±π, not −6 rad
  BOOST_TEST(std::abs(s.targetYaw() - expected) < 1e-12);
  BOOST_TEST(std::abs(at(s, 0.3).yaw_foot - expected) < 1e-12);
  for (int i = 1; i <= 300; ++i) BOOST_TEST(at(s, i * 1e-3).yaw_foot >= at(s, (i - 1) * 1e-3).yaw_foot - 1e-12);
}

BOOST_AUTO_TEST_CASE(touchdown_descent_speed_is_met_at_touchdown) {
  SwingTrajectoryConfig cfg;
  cfg.touchdown_descent_speed = 0.2;
  SwingTrajectory s(cfg);
  BOOST_TEST(s.start(Vec3::Zero(), 0.0, Vec3(0.2, 0.0, 0.0), 0.0, 0.3));
  const SwingSample td = at(s, 0.3);
  BOOST_TEST(std::abs(td.p_foot_world.z()) < 1e-12);
  BOOST_TEST(std::abs(td.v_foot_world.z() + 0.2) < 1e-9);
  BOOST_TEST(td.v_foot_world.head<2>().norm() < 1e-9);  // still tangentially at rest
  // and the late descent continues from that speed (C¹)
  const SwingSample after = at(s, 0.3 + 1e-9);
  BOOST_TEST(std::abs(after.v_foot_world.z() + 0.2) < 1e-6);
}

BOOST_AUTO_TEST_CASE(late_descent_is_c1_bounded_and_stops_at_max_depth) {
  for (const double depth : {0.04, 0.002}) {  // cruising (trapezoid) and triangular profiles
    SwingTrajectoryConfig cfg;
    cfg.max_late_descent = depth;
    cfg.late_descent_speed = 0.1;
    cfg.late_descent_acceleration = 3.0;
    SwingTrajectory s(cfg);
    const Vec3 target(0.25, 0.1, 0.01);
    BOOST_TEST(s.start(Vec3(0.0, 0.1, 0.01), 0.0, target, 0.0, 0.3));
    // C¹ at T: position and velocity continuous, acceleration steps by ≤ the bound
    const SwingSample before = at(s, 0.3 - 1e-9), after = at(s, 0.3 + 1e-9);
    BOOST_TEST((before.p_foot_world - after.p_foot_world).norm() < 1e-9);
    BOOST_TEST((before.v_foot_world - after.v_foot_world).norm() < 1e-7);
    BOOST_TEST(std::abs(after.a_foot_world.z()) <= 3.0 + 1e-12);
    double z_prev = target.z(), v_peak = 0.0;
    for (int i = 1; i <= 1000; ++i) {
      const double t = 0.3 + i * 1e-3;
      const SwingSample q = at(s, t);
      BOOST_TEST((q.p_foot_world.head<2>() - target.head<2>()).norm() < 1e-12);  // holds x, y
      BOOST_TEST(q.p_foot_world.z() <= z_prev + 1e-15);                           // only descends
      BOOST_TEST(q.p_foot_world.z() >= target.z() - depth - 1e-12);
      BOOST_TEST(std::abs(q.v_foot_world.z()) <= 0.1 + 1e-12);
      BOOST_TEST(std::abs(q.a_foot_world.z()) <= 3.0 + 1e-12);
      v_peak = std::max(v_peak, std::abs(q.v_foot_world.z()));
      z_prev = q.p_foot_world.z();
      if (i % 7 == 0) BOOST_TEST(fdError(s, t, 1e-7).v < 1e-6);
    }
    // at rest at exactly the configured depth
    const SwingSample end = at(s, 2.0);
    BOOST_TEST(std::abs(end.p_foot_world.z() - (target.z() - depth)) < 1e-12);
    BOOST_TEST(std::abs(end.v_foot_world.z()) < 1e-12);
    if (depth > 0.01) BOOST_TEST(std::abs(v_peak - 0.1) < 1e-9);  // cruises at the configured speed
    else BOOST_TEST(v_peak < 0.1);  // too short to reach it: √(a D) = 0.077 m/s
  }
}

BOOST_AUTO_TEST_CASE(retarget_mid_swing_keeps_p_v_a_continuous_and_lands_on_the_new_target) {
  for (const double t_r : {0.08, 0.2}) {  // before and after the apex
    SwingTrajectory s;
    BOOST_TEST(s.start(Vec3(0.0, 0.09, 0.0), 0.0, Vec3(0.2, 0.09, 0.0), 0.0, 0.3));
    const SwingTrajectory old = s;
    const Vec3 new_target(0.24, 0.12, 0.02);  // 4 cm further, 3 cm out, 2 cm up
    BOOST_TEST(s.retarget(t_r, new_target, 0.3));
    const SwingSample a = at(old, t_r), b = at(s, t_r);
    BOOST_TEST((a.p_foot_world - b.p_foot_world).norm() < 1e-12);
    BOOST_TEST((a.v_foot_world - b.v_foot_world).norm() < 1e-9);
    BOOST_TEST((a.a_foot_world - b.a_foot_world).norm() < 1e-7);
    BOOST_TEST(std::abs(a.yaw_foot - b.yaw_foot) < 1e-12);
    BOOST_TEST(std::abs(a.yaw_rate_foot - b.yaw_rate_foot) < 1e-9);
    // the new trajectory is smooth after t_r and ends at rest on the new target
    for (double t = t_r + 1e-3; t < 0.3; t += 1e-3) {
      const FdError e = fdError(s, t, 1e-5);
      BOOST_TEST(e.v < 1e-6);
      if (std::abs(t - s.apexTime()) > 1e-5) BOOST_TEST(e.a < 1e-4);  // C² join at the apex (above)
    }
    const SwingSample td = at(s, 0.3);
    BOOST_TEST((td.p_foot_world - new_target).norm() < 1e-10);
    BOOST_TEST(td.v_foot_world.norm() < 1e-9);
    BOOST_TEST(std::abs(td.yaw_foot - 0.3) < 1e-12);
    if (t_r < s.apexTime()) {  // the apex moved up with the target and is still reached
      BOOST_TEST(std::abs(s.apexHeight() - 0.08) < 1e-12);
      BOOST_TEST(std::abs(at(s, s.apexTime()).p_foot_world.z() - 0.08) < 1e-12);
    }
  }
}

BOOST_AUTO_TEST_CASE(retime_mid_swing_keeps_p_v_a_continuous_and_lands_on_the_target_sooner) {
  for (const double t_r : {0.08, 0.2}) {  // before and after the apex
    SwingTrajectory s;
    const Vec3 target(0.2, 0.09, 0.0);
    BOOST_TEST(s.start(Vec3(0.0, 0.09, 0.0), 0.0, target, 0.0, 0.3));
    const SwingTrajectory old = s;
    const double shorter = 0.25;
    BOOST_TEST(s.retime(t_r, shorter));
    BOOST_TEST(s.duration() == shorter);
    const SwingSample a = at(old, t_r), b = at(s, t_r);
    BOOST_TEST((a.p_foot_world - b.p_foot_world).norm() < 1e-12);
    BOOST_TEST((a.v_foot_world - b.v_foot_world).norm() < 1e-9);
    BOOST_TEST((a.a_foot_world - b.a_foot_world).norm() < 1e-7);
    for (double t = t_r + 1e-3; t < shorter; t += 1e-3) {
      const FdError e = fdError(s, t, 1e-5);
      BOOST_TEST(e.v < 1e-6);
      if (std::abs(t - s.apexTime()) > 1e-5) BOOST_TEST(e.a < 1e-4);
    }
    // on the target at the new T (x, y at the new T_h), at rest horizontally
    const SwingSample td = at(s, shorter);
    BOOST_TEST((td.p_foot_world - target).norm() < 1e-10);
    BOOST_TEST(td.v_foot_world.head<2>().norm() < 1e-9);
    BOOST_TEST((at(s, s.horizontalDuration()).p_foot_world.head<2>() - target.head<2>()).norm() < 1e-10);
  }
  // refused: too close to the new T_h, non-finite, inactive; the trajectory unchanged
  SwingTrajectory s;
  BOOST_TEST(!s.retime(0.0, 0.2));
  BOOST_TEST(s.start(Vec3::Zero(), 0.0, Vec3(0.2, 0.0, 0.0), 0.0, 0.3));
  BOOST_TEST(!s.retime(0.2, 0.22));  // T_h 0.22 − 0.2 < min_retarget_time
  BOOST_TEST(!s.retime(0.1, std::nan("")));
  BOOST_TEST(s.duration() == 0.3);
}

BOOST_AUTO_TEST_CASE(retarget_every_10ms_keeps_the_sampled_reference_smooth) {
  // The MPC moves the footstep every 10 ms by a few mm; a 1 kHz consumer
  // samples the reference each tick. Without re-fitting from (p, v, a) the
  // position would jump by the target change at each update.
  SwingTrajectory s;
  BOOST_TEST(s.start(Vec3(0.0, -0.09, 0.0), 0.0, Vec3(0.18, -0.09, 0.0), 0.0, 0.3));
  SwingSample prev = at(s, 0.0);
  double max_dv = 0.0;
  int refused = 0;
  for (int tick = 1; tick <= 300; ++tick) {
    const double t = tick * 1e-3;
    if (tick % 10 == 0) {
      const Vec3 target(0.18 + 0.0005 * tick / 10, -0.09 - 0.0002 * tick / 10, 0.0);
      if (!s.retarget(t, target, 0.002 * tick / 10)) ++refused;
    }
    const SwingSample q = at(s, t);
    BOOST_TEST((q.p_foot_world - prev.p_foot_world).norm() < 2.0 * 1e-3);  // |v| < 2 m/s
    max_dv = std::max(max_dv, (q.v_foot_world - prev.v_foot_world).norm());
    prev = q;
  }
  BOOST_TEST(max_dv < 40.0 * 1e-3);  // |a| < 40 m/s² across every update
  BOOST_TEST(refused == 5);          // within min_retarget_time = 50 ms of T: 0.26 … 0.30 (t = 0.25 allowed)
  const Vec3 last_accepted(0.18 + 0.0005 * 25, -0.09 - 0.0002 * 25, 0.0);
  BOOST_TEST((at(s, 0.3).p_foot_world - last_accepted).norm() < 1e-10);
}

BOOST_AUTO_TEST_CASE(horizontal_motion_finishes_at_its_phase_while_the_descent_runs_to_T) {
  SwingTrajectoryConfig cfg;
  cfg.horizontal_finish_phase = 0.8;
  cfg.touchdown_descent_speed = 0.15;
  SwingTrajectory s(cfg);
  const Vec3 start(0.0, 0.1, 0.0), target(0.4, 0.05, -0.01);
  BOOST_TEST(s.start(start, 0.0, target, 0.3, 0.3));
  BOOST_TEST(std::abs(s.horizontalDuration() - 0.24) < 1e-12);
  // x, y, yaw at rest on the target from T_h on; z still above it and descending
  for (double t : {0.24, 0.27, 0.2999}) {
    const SwingSample a = at(s, t);
    BOOST_TEST((a.p_foot_world.head<2>() - target.head<2>()).norm() < 1e-12);
    BOOST_TEST(a.v_foot_world.head<2>().norm() < 1e-12);
    BOOST_TEST(a.a_foot_world.head<2>().norm() < 1e-12);
    BOOST_TEST(std::abs(a.yaw_foot - 0.3) < 1e-12);
    BOOST_TEST(std::abs(a.yaw_rate_foot) < 1e-12);
    BOOST_TEST(a.p_foot_world.z() > target.z());
    BOOST_TEST(a.v_foot_world.z() < 0.0);
  }
  // before T_h the horizontal motion is the rest-to-rest quintic over T_h: halfway at T_h / 2
  const SwingSample mid = at(s, 0.12);
  BOOST_TEST(std::abs(mid.p_foot_world.x() - 0.2) < 1e-12);
  BOOST_TEST(mid.v_foot_world.x() > 0.0);
  // C² through the swing (finite differences), also across T_h (where, as at
  // the apex join, the jerk steps: an O(h) error of a central difference there)
  for (int i = 1; i < 295; ++i) {
    const double t = i * 1e-3, h = 1e-5;
    const FdError e = fdError(s, t, h);
    BOOST_TEST(e.v < 1e-6);
    if (std::abs(t - s.apexTime()) > h && std::abs(t - s.horizontalDuration()) > h) BOOST_TEST(e.a < 1e-4);
  }
  const SwingSample end = at(s, 0.3);
  BOOST_TEST((end.p_foot_world - target).norm() < 1e-12);
  BOOST_TEST(std::abs(end.v_foot_world.z() + 0.15) < 1e-12);
  // retargets land on the new target by T_h and are refused within min_retarget_time of it
  const Vec3 moved(0.43, 0.04, -0.01);
  BOOST_TEST(s.retarget(0.15, moved, 0.3));
  BOOST_TEST((at(s, 0.24).p_foot_world.head<2>() - moved.head<2>()).norm() < 1e-12);
  BOOST_TEST(!s.retarget(0.2, Vec3(0.5, 0.0, -0.01), 0.3));  // T_h − t = 0.04 < 0.05, though T − t = 0.1
  BOOST_TEST((at(s, 0.24).p_foot_world.head<2>() - moved.head<2>()).norm() < 1e-12);
}

BOOST_AUTO_TEST_CASE(invalid_starts_and_retargets_are_refused_and_change_nothing) {
  SwingTrajectory s;
  const Vec3 nan(std::nan(""), 0.0, 0.0);
  BOOST_TEST(!s.retarget(0.1, Vec3::Zero(), 0.0));  // inactive
  BOOST_TEST(!s.start(nan, 0.0, Vec3::Zero(), 0.0, 0.3));
  BOOST_TEST(!s.start(Vec3::Zero(), 0.0, Vec3::Zero(), 0.0, 0.05));  // < 2 min_retarget_time
  BOOST_TEST(!s.active());
  BOOST_TEST(s.start(Vec3::Zero(), 0.0, Vec3(0.2, 0.0, 0.0), 0.0, 0.3));
  const SwingTrajectory before = s;
  BOOST_TEST(!s.retarget(0.26, Vec3(0.3, 0.0, 0.0), 0.0));  // T − t < 0.05
  BOOST_TEST(!s.retarget(0.35, Vec3(0.3, 0.0, 0.0), 0.0));  // late
  BOOST_TEST(!s.retarget(-0.01, Vec3(0.3, 0.0, 0.0), 0.0));
  BOOST_TEST(!s.retarget(0.1, nan, 0.0));
  BOOST_TEST(!s.retarget(0.1, Vec3(0.3, 0.0, 0.0), std::nan("")));
  BOOST_TEST(!s.start(Vec3::Zero(), 0.0, Vec3::Zero(), 0.0, std::nan("")));
  for (double t = 0.0; t < 0.5; t += 0.01)
    BOOST_TEST((at(s, t).p_foot_world - at(before, t).p_foot_world).norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(bad_config_is_rejected_naming_the_field) {
  struct Case {
    void (*mutate)(SwingTrajectoryConfig&);
    const char* field;
  };
  const Case cases[] = {
      {[](SwingTrajectoryConfig& c) { c.apex_height = 0.0; }, "SwingTrajectoryConfig.apex_height = 0"},
      {[](SwingTrajectoryConfig& c) { c.apex_phase = 0.9; }, "SwingTrajectoryConfig.apex_phase = 0.9"},
      {[](SwingTrajectoryConfig& c) { c.horizontal_finish_phase = 1.1; }, "horizontal_finish_phase = 1.1"},
      // not before the apex (0.6)
      {[](SwingTrajectoryConfig& c) { c.apex_phase = 0.6; c.horizontal_finish_phase = 0.55; },
       "horizontal_finish_phase = 0.55"},
      {[](SwingTrajectoryConfig& c) { c.touchdown_descent_speed = -0.1; }, "touchdown_descent_speed = -0.1"},
      {[](SwingTrajectoryConfig& c) { c.late_descent_speed = std::nan(""); }, "late_descent_speed"},
      {[](SwingTrajectoryConfig& c) { c.late_descent_acceleration = 0.0; }, "late_descent_acceleration = 0"},
      {[](SwingTrajectoryConfig& c) { c.min_retarget_time = 0.0; }, "min_retarget_time = 0"},
      // 0.5 m/s at 3 m/s² needs 0.0417 m to stop
      {[](SwingTrajectoryConfig& c) { c.touchdown_descent_speed = 0.5; c.max_late_descent = 0.03; },
       "max_late_descent = 0.03"},
  };
  for (const Case& c : cases) {
    SwingTrajectoryConfig cfg;
    c.mutate(cfg);
    bool thrown = false;
    try {
      SwingTrajectory s(cfg);
    } catch (const std::invalid_argument& e) {
      thrown = true;
      BOOST_TEST(messageNames(e, c.field), e.what());
      BOOST_TEST(messageNames(e, "expected"));
    }
    BOOST_TEST(thrown, c.field);
  }
  BOOST_CHECK_NO_THROW(SwingTrajectory{SwingTrajectoryConfig{}});
}

BOOST_AUTO_TEST_CASE(start_retarget_and_sample_allocate_nothing) {
  SwingTrajectory s;
  SwingSample out;
  double z_sum = 0.0;
  const long before = poise::test::heapAllocations();
  for (int step = 0; step < 20; ++step) {
    s.start(Vec3(0.2 * step, 0.0, 0.0), 0.0, Vec3(0.2 * step + 0.2, 0.0, 0.0), 0.1, 0.3);
    for (int tick = 0; tick < 400; ++tick) {
      if (tick % 10 == 0) s.retarget(tick * 1e-3, Vec3(0.2 * step + 0.21, 0.01, 0.0), 0.1);
      s.sample(tick * 1e-3, out);
      z_sum += out.p_foot_world.z();
    }
  }
  BOOST_TEST(poise::test::heapAllocations() == before);
  BOOST_TEST(z_sum > 0.0);
}
