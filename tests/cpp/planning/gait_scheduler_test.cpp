// GaitScheduler, driven tick by tick (1 kHz) against a simulated F/T: the
// feet in contact share the weight in proportion to their force ramps, the
// swing foot feels the ground from a chosen swing time on. Asserts: the phase
// sequence and durations of a start → N steps → stop walk; the force ramps
// bounded, continuous (per-tick change within the smoothstep's slope),
// monotonic, never both feet unloaded; early touchdown shortens the swing and
// switches support at once; late touchdown extends it while the reference
// keeps descending; a missed touchdown times out once and keeps the stance
// foot loaded; scuffs before min_touchdown_fraction are ignored; a touchdown
// within on_schedule_window keeps the lift-off's time; start/stop
// in every phase; footsteps from a LipmMpc plan (stored, re-targeted, stale
// plans refused); step timing changes; invalid dt; no allocation per tick;
// configuration errors naming the field.
#define BOOST_TEST_MODULE gait_scheduler
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "poise/planning/gait_scheduler.hpp"
#include "support/allocation_counter.hpp"

using namespace poise;

namespace poise {  // printable in BOOST_TEST messages
std::ostream& operator<<(std::ostream& os, FootstepUpdate u) { return os << to_string(u); }
}  // namespace poise

namespace {

constexpr double kDt = 1e-3;
constexpr double kWeight = 441.0;  // pa45: 45 kg

// A walk against a simulated F/T sensor (forces from the previous tick's output).
struct Walk {
  GaitScheduler g;
  GaitOutput out;
  double touchdown_at{0.3};            // swing time from which the ground pushes on the swing foot [s]
  double scuff_from{-1.0}, scuff_to{-1.0};  // a contact window during the swing [s]
  bool measured{false};
  std::array<Vec3, 2> p_measured{{Vec3::Zero(), Vec3::Zero()}};
  long ticks{0};

  explicit Walk(const GaitSchedulerConfig& c = GaitSchedulerConfig{}) : g(c) {
    g.reset(Vec3(0.0, 0.09, 0.0), 0.0, Vec3(0.0, -0.09, 0.0), 0.0);
  }

  GaitInput input() const {
    GaitInput in;
    in.dt = kDt;
    double sum = 0.0;
    for (const auto& f : out.feet)
      if (f.in_contact) sum += f.force_scale;
    for (int k = 0; k < 2; ++k) {
      const FootGaitState& f = out.feet[k];
      if (f.in_contact) {
        in.normal_force[k] = sum > 0.0 ? kWeight * f.force_scale / sum : 0.0;
      } else {
        const double ts = out.time_in_phase;
        const bool ground = ts >= touchdown_at - 1e-9 || (ts >= scuff_from && ts < scuff_to);
        in.normal_force[k] = ground ? 300.0 : 0.0;
      }
    }
    in.foot_pose_valid = measured;
    in.p_foot_world = p_measured;
    return in;
  }

  // One tick without Boost.Test assertions (for the allocation count).
  bool tickRaw() {
    ++ticks;
    return g.update(input(), out);
  }
  const GaitOutput& tick() {
    BOOST_REQUIRE(tickRaw());
    return out;
  }

  // Ticks until pred(out) holds (at most max_ticks); returns whether it did.
  template <class Pred>
  bool runUntil(Pred pred, int max_ticks = 20000) {
    for (int i = 0; i < max_ticks; ++i)
      if (pred(tick())) return true;
    return false;
  }
};

struct Transition {
  GaitPhase phase;
  long tick;
  FootSide swing;
};

}  // namespace

BOOST_AUTO_TEST_CASE(smooth_ramp_is_the_c1_smoothstep) {
  BOOST_TEST(smoothRamp(-1.0) == 0.0);
  BOOST_TEST(smoothRamp(0.0) == 0.0);
  BOOST_TEST(smoothRamp(0.5) == 0.5);
  BOOST_TEST(std::abs(smoothRamp(0.25) - 0.15625) < 1e-15);
  BOOST_TEST(smoothRamp(1.0) == 1.0);
  BOOST_TEST(smoothRamp(2.0) == 1.0);
  BOOST_TEST(smoothRamp(std::nan("")) == 0.0);
  const double h = 1e-6;  // zero slope at both ends
  BOOST_TEST(smoothRamp(h) / h < 1e-5);
  BOOST_TEST((1.0 - smoothRamp(1.0 - h)) / h < 1e-5);
}

BOOST_AUTO_TEST_CASE(start_n_steps_stop_phase_sequence_and_timings) {
  Walk w;
  BOOST_TEST(w.g.setFootstepTarget(FootSide::kLeft, Vec3(0.2, 0.09, 0.0), 0.0) == FootstepUpdate::kStored);
  w.g.requestStart(FootSide::kLeft);
  std::vector<Transition> tr;
  tr.push_back({w.out.phase, 0, w.out.swing_side});
  int liftoffs = 0, touchdowns = 0, started = 0, stopped = 0;
  double x_front = 0.0;
  for (int i = 0; i < 6000 && stopped == 0; ++i) {
    const GaitOutput& o = w.tick();
    if (o.phase != tr.back().phase) tr.push_back({o.phase, w.ticks, o.swing_side});
    liftoffs += o.events.liftoff;
    started += o.events.walking_started;
    stopped += o.events.walking_stopped;
    BOOST_TEST(!o.events.early_touchdown);
    BOOST_TEST(!o.events.late_touchdown);
    BOOST_TEST(!o.events.touchdown_timeout);
    if (o.events.touchdown) {
      ++touchdowns;
      BOOST_TEST(o.step_index == touchdowns);
      // the landed foot is where it was sent
      const int k = footIndex(o.events.side);
      x_front = 0.2 * touchdowns;
      BOOST_TEST(std::abs(o.feet[k].reference.p_foot_world.x() - x_front) < 1e-6);
      BOOST_TEST(std::abs(o.feet[k].reference.p_foot_world.z()) < 1e-4);
      // next footstep for the trailing foot, 0.2 m ahead of the landed one
      const double y = o.swing_side == FootSide::kLeft ? 0.09 : -0.09;
      BOOST_TEST(w.g.setFootstepTarget(o.swing_side, Vec3(x_front + 0.2, y, 0.0), 0.0) == FootstepUpdate::kStored);
    }
    if (o.phase == GaitPhase::kSingleSupport && o.step_index == 5 && !o.stop_pending) w.g.requestStop();
  }
  BOOST_TEST(started == 1);
  BOOST_TEST(stopped == 1);
  BOOST_TEST(liftoffs == 6);
  BOOST_TEST(touchdowns == 6);
  // Standing → Starting → (SS → DS) × 5 → SS → Stopping → Standing
  const GaitPhase S = GaitPhase::kSingleSupport, D = GaitPhase::kDoubleSupport;
  const std::vector<GaitPhase> expected{GaitPhase::kStanding, GaitPhase::kStarting, S, D, S, D, S, D, S, D, S, D, S,
                                        GaitPhase::kStopping, GaitPhase::kStanding};
  BOOST_REQUIRE(tr.size() == expected.size());
  for (std::size_t i = 0; i < tr.size(); ++i) BOOST_TEST((tr[i].phase == expected[i]), "transition " << i);
  for (std::size_t i = 1; i + 1 < tr.size(); ++i) {
    const double d = (tr[i + 1].tick - tr[i].tick) * kDt;
    switch (tr[i].phase) {
      case GaitPhase::kStarting: BOOST_TEST(std::abs(d - 0.5) < 1.5e-3); break;
      // planned 0.3 s + the detector's dwell (3 ticks) + one tick of sensing latency
      case GaitPhase::kSingleSupport: BOOST_TEST((d >= 0.3 && d <= 0.306), "swing " << d); break;
      case GaitPhase::kDoubleSupport:
      case GaitPhase::kStopping: BOOST_TEST(std::abs(d - 0.1) < 1.5e-3, "double support " << d); break;
      default: break;
    }
  }
  // the swing side alternates, left first
  FootSide expect = FootSide::kLeft;
  for (const Transition& t : tr)
    if (t.phase == S) {
      BOOST_TEST((t.swing == expect));
      expect = otherSide(expect);
    }
  // ends standing on both feet, fully loaded, at the last footsteps
  BOOST_TEST((w.out.phase == GaitPhase::kStanding));
  for (const FootGaitState& f : w.out.feet) {
    BOOST_TEST(f.in_contact);
    BOOST_TEST(f.force_scale == 1.0);
  }
  BOOST_TEST(std::abs(w.out.feet[0].reference.p_foot_world.x() - 1.0) < 1e-6);  // left: steps 1, 3, 5
  BOOST_TEST(std::abs(w.out.feet[1].reference.p_foot_world.x() - 1.2) < 1e-6);  // right: steps 2, 4, 6
}

BOOST_AUTO_TEST_CASE(force_ramps_are_bounded_continuous_monotonic_and_never_both_unloaded) {
  GaitSchedulerConfig cfg;
  cfg.load_ramp_duration = 0.05;
  cfg.unload_ramp_duration = 0.04;
  Walk w(cfg);
  w.g.requestStart(FootSide::kRight);
  GaitOutput prev = w.out;
  const double max_step_load = 1.5 * kDt / cfg.load_ramp_duration + 1e-12;    // smoothstep's peak slope
  const double max_step_unload = 1.5 * kDt / cfg.unload_ramp_duration + 1e-12;
  int mid_load_checked = 0;
  for (int i = 0; i < 4000; ++i) {
    const GaitOutput& o = w.tick();
    double max_loaded = 0.0;
    for (int k = 0; k < 2; ++k) {
      const FootGaitState& f = o.feet[k];
      BOOST_TEST(f.force_scale >= 0.0);
      BOOST_TEST(f.force_scale <= 1.0);
      BOOST_TEST(std::abs(f.normal_force_max - f.force_scale * cfg.full_normal_force) < 1e-9);
      const double change = f.force_scale - prev.feet[k].force_scale;
      BOOST_TEST(change <= max_step_load, "foot " << k << " tick " << i);   // no jump up
      BOOST_TEST(-change <= max_step_unload, "foot " << k << " tick " << i);  // no jump down
      if (!f.in_contact) BOOST_TEST(f.force_scale == 0.0);
      if (f.in_contact) max_loaded = std::max(max_loaded, f.force_scale);
      // monotonic within a phase: the stance (landed) foot loads, the next swing unloads
      if (o.phase == prev.phase && o.phase == GaitPhase::kDoubleSupport) {
        if (k == footIndex(o.stance_side)) BOOST_TEST(change >= 0.0);
        else BOOST_TEST(change <= 0.0);
      }
      if (o.phase == prev.phase && o.phase == GaitPhase::kStarting && k == footIndex(o.swing_side))
        BOOST_TEST(change <= 0.0);
    }
    BOOST_TEST(max_loaded == 1.0, "tick " << i);  // one foot in contact always carries full load
    if (o.events.liftoff) {  // the lifting foot was (almost) unloaded on the tick before
      BOOST_TEST(prev.feet[footIndex(o.events.side)].force_scale < 0.01);
      BOOST_TEST(prev.feet[footIndex(o.events.side)].in_contact);
    }
    if (o.events.touchdown) BOOST_TEST(o.feet[footIndex(o.events.side)].force_scale == 0.0);
    // half way through the load ramp the smoothstep is at one half
    if (o.phase == GaitPhase::kDoubleSupport && std::abs(o.time_in_phase - 0.025) < 0.4e-3) {
      BOOST_TEST(std::abs(o.feet[footIndex(o.stance_side)].force_scale - 0.5) < 0.02);
      ++mid_load_checked;
    }
    prev = o;
  }
  BOOST_TEST(mid_load_checked > 3);
}

BOOST_AUTO_TEST_CASE(early_touchdown_shortens_the_swing_and_switches_support_at_once) {
  Walk w;
  w.touchdown_at = 0.2;  // the ground is 0.1 s early
  BOOST_TEST(w.g.setFootstepTarget(FootSide::kLeft, Vec3(0.25, 0.09, 0.0), 0.0) == FootstepUpdate::kStored);
  w.g.requestStart(FootSide::kLeft);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.liftoff; }));
  const long liftoff_tick = w.ticks;
  GaitOutput before_td;
  BOOST_REQUIRE(w.runUntil([&](const GaitOutput& o) {
    if (!o.events.touchdown) before_td = o;
    return o.events.touchdown;
  }));
  const GaitOutput td = w.out;
  const double swing = (w.ticks - liftoff_tick) * kDt;
  BOOST_TEST((swing > 0.2 && swing < 0.206), "swing " << swing);
  BOOST_TEST(td.events.early_touchdown);
  BOOST_TEST(!td.events.late_touchdown);
  BOOST_TEST((td.events.side == FootSide::kLeft));
  BOOST_TEST((td.phase == GaitPhase::kDoubleSupport));
  BOOST_TEST(td.feet[0].in_contact);
  BOOST_TEST(!td.feet[0].swinging);
  BOOST_TEST((td.stance_side == FootSide::kLeft));
  BOOST_TEST((td.swing_side == FootSide::kRight));
  BOOST_TEST(before_td.time_to_touchdown > 0.09);  // it was still planned ~0.1 s ahead
  // the support pose is where the swing reference was (still short of the target)
  const SwingSample& last = before_td.feet[0].reference;
  BOOST_TEST((td.feet[0].reference.p_foot_world - last.p_foot_world).norm() < 5e-3);
  BOOST_TEST(td.feet[0].reference.p_foot_world.x() < 0.25 - 0.01);
  BOOST_TEST(td.feet[0].reference.v_foot_world.norm() == 0.0);
  // the schedule moved: the next lift-off one double support after the early touchdown
  BOOST_TEST(std::abs(td.time_to_liftoff - 0.1) < 1e-9);
  const long td_tick = w.ticks;
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.liftoff; }));
  BOOST_TEST(std::abs((w.ticks - td_tick) * kDt - 0.1) < 1.5e-3);
  BOOST_TEST((w.out.events.side == FootSide::kRight));
}

// Support-base planning lands a swing sooner: shortenSwing mid-swing moves the planned touchdown (and the
// swing reaches its target by then); refused when not shorter, below the range or outside single support.
BOOST_AUTO_TEST_CASE(a_swing_in_progress_can_be_made_to_land_sooner) {
  Walk w;
  w.touchdown_at = 1.0;  // no ground contact before the planned landing: the schedule decides
  BOOST_TEST(!w.g.shortenSwing(0.2));  // standing
  BOOST_TEST(w.g.setFootstepTarget(FootSide::kLeft, Vec3(0.25, 0.09, 0.0), 0.0) == FootstepUpdate::kStored);
  w.g.requestStart(FootSide::kLeft);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.liftoff; }));
  for (int i = 0; i < 100; ++i) w.tick();  // 0.1 s into the 0.3 s swing
  BOOST_TEST(!w.g.shortenSwing(0.35));  // longer
  BOOST_TEST(!w.g.shortenSwing(0.05));  // below T_ss's range
  BOOST_TEST(w.g.shortenSwing(0.22));
  w.tick();
  BOOST_TEST(std::abs(w.out.phase_duration - 0.22) < 1e-12);
  BOOST_TEST(std::abs(w.out.time_to_touchdown - (0.22 - w.out.time_in_phase)) < 1e-12);
  BOOST_TEST((w.g.swingTrajectory().targetWorld() - Vec3(0.25, 0.09, 0.0)).norm() < 1e-12);
  w.touchdown_at = 0.22;
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.touchdown; }));
  BOOST_TEST(!w.out.events.early_touchdown);  // on the new schedule
  BOOST_TEST(!w.out.events.late_touchdown);
  BOOST_TEST(!w.g.shortenSwing(0.15));  // double support
}

// A contact within on_schedule_window before T_ss is the touchdown even with
// min_touchdown_fraction 1, and the double support absorbs the advance: the
// lift-off comes at T_ss + T_ds after the previous one, as planned. Earlier
// than the window it is not accepted before T_ss.
BOOST_AUTO_TEST_CASE(a_touchdown_within_the_on_schedule_window_keeps_the_lift_off_time) {
  for (const double ground_at : {0.285, 0.25}) {
    GaitSchedulerConfig c;
    c.min_touchdown_fraction = 1.0;
    c.on_schedule_window = 0.03;
    Walk w(c);
    w.touchdown_at = ground_at;
    w.g.requestStart(FootSide::kLeft);
    BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.liftoff; }));
    const long liftoff_tick = w.ticks;
    BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.touchdown; }));
    const GaitOutput td = w.out;
    const double swing = (w.ticks - liftoff_tick) * kDt;
    BOOST_TEST_CONTEXT("ground from " << ground_at << " s") {
      BOOST_TEST(!td.events.early_touchdown);
      BOOST_TEST((td.phase == GaitPhase::kDoubleSupport));
      if (ground_at > 0.27) {  // within the window: accepted at once (detector dwell), on schedule
        BOOST_TEST((swing > 0.285 && swing < 0.29), "swing " << swing);
        BOOST_TEST((td.touchdown_advance > 0.01 && td.touchdown_advance < 0.015), td.touchdown_advance);
        BOOST_TEST(std::abs(td.phase_duration - (0.1 + td.touchdown_advance)) < 1e-9);
        BOOST_TEST(std::abs(td.time_to_liftoff - (0.3 + 0.1 - swing)) < 1.5e-3);
      } else {  // 50 ms early: waits for the window (T_ss − 30 ms), then on schedule
        BOOST_TEST((swing > 0.27 - 1e-6 && swing < 0.2715), "swing " << swing);
        BOOST_TEST(std::abs(td.touchdown_advance - 0.03) < 1.5e-3);
      }
      // the next lift-off comes T_ss + T_ds after the previous one: the schedule did not move
      BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.liftoff; }));
      BOOST_TEST(std::abs((w.ticks - liftoff_tick) * kDt - 0.4) < 1.5e-3);
      BOOST_TEST(w.out.touchdown_advance == 0.0);  // swinging again
    }
  }
  // without the window the same 15 ms early contact waits for T_ss
  GaitSchedulerConfig c;
  c.min_touchdown_fraction = 1.0;
  Walk w(c);
  w.touchdown_at = 0.285;
  w.g.requestStart(FootSide::kLeft);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.liftoff; }));
  const long liftoff_tick = w.ticks;
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.touchdown; }));
  BOOST_TEST(std::abs((w.ticks - liftoff_tick) * kDt - 0.3) < 1.5e-3);
  BOOST_TEST(w.out.touchdown_advance == 0.0);
}

BOOST_AUTO_TEST_CASE(measured_foot_poses_start_the_swing_and_hold_the_support) {
  Walk w;
  w.touchdown_at = 0.25;
  w.measured = true;
  w.p_measured = {Vec3(0.01, 0.095, 0.002), Vec3(-0.005, -0.088, 0.001)};
  BOOST_TEST(w.g.setFootstepTarget(FootSide::kLeft, Vec3(0.2, 0.09, 0.0), 0.0) == FootstepUpdate::kStored);
  w.g.requestStart(FootSide::kLeft);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.liftoff; }));
  // the swing starts where the foot is, not at the held pose (no jump of the swing task's error)
  BOOST_TEST((w.out.feet[0].reference.p_foot_world - w.p_measured[0]).norm() < 1e-9);
  w.p_measured[0] = Vec3(0.19, 0.091, 0.003);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.touchdown; }));
  BOOST_TEST((w.out.feet[0].reference.p_foot_world - Vec3(0.19, 0.091, 0.003)).norm() < 1e-12);
}

BOOST_AUTO_TEST_CASE(late_touchdown_extends_the_swing_and_keeps_descending) {
  Walk w;
  w.touchdown_at = 0.38;  // the ground is 8 cm·s late (a hole)
  const Vec3 target(0.2, -0.09, 0.0);
  BOOST_TEST(w.g.setFootstepTarget(FootSide::kRight, target, 0.0) == FootstepUpdate::kStored);
  w.g.requestStart(FootSide::kRight);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.liftoff; }));
  const SwingTrajectoryConfig& sc = w.g.config().swing;
  double z_prev = 1.0;
  int late_ticks = 0;
  while (!w.tick().events.touchdown) {
    BOOST_REQUIRE(w.ticks < 5000);
    const GaitOutput& o = w.out;
    BOOST_TEST((o.phase == GaitPhase::kSingleSupport));
    BOOST_TEST(!o.events.touchdown_timeout);
    BOOST_TEST(o.feet[0].force_scale == 1.0);  // the stance foot stays loaded
    if (o.time_in_phase > 0.3 + 1e-9) {
      ++late_ticks;
      BOOST_TEST(o.touchdown_late);
      BOOST_TEST(!o.touchdown_overdue);
      BOOST_TEST(o.time_to_touchdown == 0.0);
      const SwingSample& r = o.feet[1].reference;
      BOOST_TEST(r.p_foot_world.z() < target.z());  // below the planned touchdown height
      BOOST_TEST(r.p_foot_world.z() < z_prev);       // and still going down
      BOOST_TEST(std::abs(r.v_foot_world.z()) <= sc.late_descent_speed + 1e-12);
      BOOST_TEST((r.p_foot_world.head<2>() - target.head<2>()).norm() < 1e-12);
      z_prev = r.p_foot_world.z();
    } else if (o.time_in_phase < 0.3 - 1e-9) {
      BOOST_TEST(!o.touchdown_late);
    }
  }
  BOOST_TEST(late_ticks >= 80);
  const GaitOutput& td = w.out;
  BOOST_TEST(td.events.late_touchdown);
  BOOST_TEST(!td.events.early_touchdown);
  BOOST_TEST((td.phase == GaitPhase::kDoubleSupport));
  BOOST_TEST(td.feet[1].in_contact);
  BOOST_TEST(td.feet[1].reference.p_foot_world.z() < -0.003);  // landed below the plan, held there
}

BOOST_AUTO_TEST_CASE(missed_touchdown_times_out_once_and_never_unloads_the_stance_foot) {
  Walk w;
  w.touchdown_at = 100.0;  // no ground
  w.g.requestStart(FootSide::kLeft);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.liftoff; }));
  const long lo = w.ticks;
  int timeouts = 0;
  long timeout_tick = 0;
  for (int i = 0; i < 1500; ++i) {
    const GaitOutput& o = w.tick();
    if (o.events.touchdown_timeout) {
      ++timeouts;
      timeout_tick = w.ticks;
      BOOST_TEST((o.events.side == FootSide::kLeft));
    }
    BOOST_TEST((o.phase == GaitPhase::kSingleSupport));
    BOOST_TEST(o.feet[1].in_contact);
    BOOST_TEST(o.feet[1].force_scale == 1.0);
    BOOST_TEST(o.touchdown_overdue == (o.time_in_phase > 0.3 + 0.15));
  }
  BOOST_TEST(timeouts == 1);
  BOOST_TEST(std::abs((timeout_tick - lo) * kDt - 0.451) < 1.5e-3);
  // the swing reference rests at the late descent's depth
  const SwingSample& r = w.out.feet[0].reference;
  BOOST_TEST(std::abs(r.p_foot_world.z() + w.g.config().swing.max_late_descent) < 1e-12);
  BOOST_TEST(r.v_foot_world.norm() == 0.0);
  // contact at last: a late touchdown, walking goes on
  w.touchdown_at = 0.0;
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.touchdown; }, 10));
  BOOST_TEST(w.out.events.late_touchdown);
  BOOST_TEST((w.out.phase == GaitPhase::kDoubleSupport));
}

BOOST_AUTO_TEST_CASE(scuff_before_min_touchdown_fraction_is_not_a_touchdown) {
  Walk w;
  w.scuff_from = 0.05;
  w.scuff_to = 0.09;  // 40 ms of 300 N: the detector does report contact
  w.g.requestStart(FootSide::kLeft);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.liftoff; }));
  bool detector_saw_it = false;
  BOOST_REQUIRE(w.runUntil([&](const GaitOutput& o) {
    detector_saw_it |= o.feet[0].contact_detected && o.phase == GaitPhase::kSingleSupport;
    return o.events.touchdown;
  }));
  BOOST_TEST(detector_saw_it);
  BOOST_TEST(!w.out.events.early_touchdown);  // the real touchdown, on time
  BOOST_TEST(!w.out.events.late_touchdown);
}

BOOST_AUTO_TEST_CASE(stop_before_the_first_unload_returns_to_standing) {
  Walk w;
  w.g.requestStart(FootSide::kLeft);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.phase == GaitPhase::kStarting; }));
  w.runUntil([](const GaitOutput& o) { return o.time_in_phase > 0.2; });
  w.g.requestStop();
  w.tick();
  BOOST_TEST(w.out.events.walking_stopped);
  BOOST_TEST((w.out.phase == GaitPhase::kStanding));
  BOOST_TEST(w.out.feet[0].force_scale == 1.0);
  BOOST_TEST(!w.runUntil([](const GaitOutput& o) { return o.events.liftoff || o.phase != GaitPhase::kStanding; },
                         2000));
}

BOOST_AUTO_TEST_CASE(stop_in_double_support_takes_effect_at_once_or_after_the_started_step) {
  for (const double stop_at : {0.02, 0.08}) {  // before / after the unload ramp began (at 0.1 − 0.04)
    Walk w;
    w.g.requestStart(FootSide::kLeft);
    BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.touchdown; }));
    const long td = w.ticks;
    w.runUntil([&](const GaitOutput& o) { return o.time_in_phase >= stop_at - 1e-9; });
    const double landed_scale = w.out.feet[0].force_scale;
    w.g.requestStop();
    w.tick();
    if (stop_at < 0.06) {
      BOOST_TEST((w.out.phase == GaitPhase::kStopping));   // at once, on the same clock
      BOOST_TEST(std::abs(w.out.time_in_phase - stop_at - kDt) < 1e-9);
      BOOST_TEST(w.out.feet[0].force_scale >= landed_scale);  // the load ramp goes on
      BOOST_TEST(w.out.feet[1].force_scale == 1.0);           // nobody unloads
      BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.walking_stopped; }));
      BOOST_TEST(std::abs((w.ticks - td) * kDt - 0.1) < 1.5e-3);  // one double support after touchdown
      BOOST_TEST(w.g.detector(FootSide::kLeft).inContact());
    } else {
      BOOST_TEST((w.out.phase == GaitPhase::kDoubleSupport));  // the unload is not reversed
      BOOST_TEST(w.out.stop_pending);
      int liftoffs = 0;
      BOOST_REQUIRE(w.runUntil([&](const GaitOutput& o) {
        liftoffs += o.events.liftoff;
        return o.events.walking_stopped;
      }));
      BOOST_TEST(liftoffs == 1);  // the right foot's step, then stop
      BOOST_TEST(w.out.step_index == 2);
    }
    for (const FootGaitState& f : w.out.feet) BOOST_TEST(f.force_scale == 1.0);
  }
}

BOOST_AUTO_TEST_CASE(start_while_stopping_restarts_and_start_while_walking_cancels_a_stop) {
  Walk w;
  w.g.requestStart(FootSide::kLeft);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.phase == GaitPhase::kSingleSupport; }));
  w.g.requestStop();
  BOOST_TEST(w.tick().stop_pending);
  w.g.requestStart(FootSide::kLeft);  // changed our mind
  BOOST_TEST(!w.tick().stop_pending);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.touchdown; }));
  BOOST_TEST((w.out.phase == GaitPhase::kDoubleSupport));
  w.g.requestStop();
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.phase == GaitPhase::kStopping; }));
  w.g.requestStart(FootSide::kRight);  // kept until standing
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.walking_stopped; }));
  w.tick();
  BOOST_TEST(w.out.events.walking_started);
  BOOST_TEST((w.out.phase == GaitPhase::kStarting));
  BOOST_TEST((w.out.swing_side == FootSide::kRight));
  BOOST_TEST(w.out.step_index == 0);
}

BOOST_AUTO_TEST_CASE(footsteps_from_the_lipm_mpc_plan) {
  LipmMpc mpc{LipmMpcConfig{}};
  LipmMpcInput in;
  in.c_com_world = Vec2(0.0, -0.05);
  in.p_stance_world = Vec2(0.0, -0.09);
  in.stance_side = FootSide::kRight;
  in.time_remaining = 0.3;
  in.v_cmd_heading = Vec2(0.3, 0.0);
  mpc.solve(in);
  const LipmPlan plan = mpc.plan();
  BOOST_REQUIRE(plan.footstep_side[0] == static_cast<int>(FootSide::kLeft));

  Walk w;
  BOOST_TEST(w.g.applyPlan(plan, 0.01) == FootstepUpdate::kStored);  // standing: stored for the first swing
  w.g.requestStart(FootSide::kLeft);
  w.tick();
  BOOST_TEST(w.g.applyPlan(plan, 0.01) == FootstepUpdate::kStored);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.liftoff; }));
  const Vec3 p1(plan.footsteps_world(0, 0), plan.footsteps_world(0, 1), 0.01);
  BOOST_TEST((w.g.swingTrajectory().targetWorld() - p1).norm() < 1e-12);

  // mid swing: a new plan (the CoM moved) re-targets the swing foot
  w.runUntil([](const GaitOutput& o) { return o.time_in_phase > 0.1; });
  in.c_com_world = Vec2(0.05, -0.07);
  in.v_com_world = Vec2(0.3, -0.05);
  in.time_remaining = 0.2;
  mpc.solve(in);
  const LipmPlan plan2 = mpc.plan();
  BOOST_TEST(w.g.applyPlan(plan2, 0.01) == FootstepUpdate::kRetargeted);
  const Vec3 p1b(plan2.footsteps_world(0, 0), plan2.footsteps_world(0, 1), 0.01);
  BOOST_TEST((w.g.swingTrajectory().targetWorld() - p1b).norm() < 1e-12);
  BOOST_TEST((p1b - p1).norm() > 1e-3);  // it did move

  // a plan made with the left foot as stance (first footstep: right) is stale here
  LipmMpcInput stale = in;
  stale.stance_side = FootSide::kLeft;
  stale.p_stance_world = Vec2(0.0, 0.09);
  mpc.solve(stale);
  BOOST_TEST(w.g.applyPlan(mpc.plan(), 0.01) == FootstepUpdate::kInvalid);
  BOOST_TEST((w.g.swingTrajectory().targetWorld() - p1b).norm() < 1e-12);
  BOOST_TEST(w.g.applyPlan(plan2, std::nan("")) == FootstepUpdate::kInvalid);
  BOOST_TEST(w.g.setFootstepTarget(FootSide::kLeft, Vec3(std::nan(""), 0.0, 0.0), 0.0) == FootstepUpdate::kInvalid);

  // too close to touchdown: frozen
  w.runUntil([](const GaitOutput& o) { return o.time_in_phase > 0.27; });
  BOOST_TEST(w.g.applyPlan(plan2, 0.01) == FootstepUpdate::kFrozen);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.touchdown; }));
  BOOST_TEST((w.out.feet[0].reference.p_foot_world - p1b).norm() < 1e-4);  // landed on the plan's footstep
}

BOOST_AUTO_TEST_CASE(step_timing_changes_apply_from_the_next_phase) {
  Walk w;
  w.g.requestStart(FootSide::kLeft);
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.touchdown; }));
  w.runUntil([](const GaitOutput& o) { return o.time_in_phase > 0.03; });
  BOOST_TEST(!w.g.setStepTiming(0.35, 0.05));       // the 0.04 + 0.04 s ramps do not fit
  BOOST_TEST(!w.g.setStepTiming(std::nan(""), 0.12));
  BOOST_TEST(!w.g.setStepTiming(0.05, 0.12));        // swing too short
  BOOST_TEST(w.g.singleSupportDuration() == 0.3);
  BOOST_TEST(w.g.setStepTiming(0.35, 0.12));
  BOOST_TEST(w.out.phase_duration == 0.1);  // this double support keeps its duration
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.liftoff; }));
  BOOST_TEST(std::abs(w.out.phase_duration - 0.35) < 1e-12);
  BOOST_TEST(std::abs(w.g.swingTrajectory().duration() - 0.35) < 1e-12);
  w.touchdown_at = 0.35;
  BOOST_REQUIRE(w.runUntil([](const GaitOutput& o) { return o.events.touchdown; }));
  BOOST_TEST(!w.out.events.late_touchdown);
  BOOST_TEST(std::abs(w.out.phase_duration - 0.12) < 1e-12);
}

BOOST_AUTO_TEST_CASE(invalid_dt_advances_nothing) {
  Walk w;
  w.g.requestStart(FootSide::kLeft);
  w.tick();
  w.tick();
  const double t = w.out.time_in_phase;
  GaitInput in = w.input();
  for (const double dt : {std::nan(""), 0.0, -1e-3, 2.0}) {
    in.dt = dt;
    GaitOutput o;
    BOOST_TEST(!w.g.update(in, o));
    BOOST_TEST(o.time_in_phase == t);
    BOOST_TEST((o.phase == GaitPhase::kStarting));
  }
}

BOOST_AUTO_TEST_CASE(a_whole_walk_allocates_nothing_per_tick) {
  LipmMpc mpc{LipmMpcConfig{}};
  LipmMpcInput in;
  in.p_stance_world = Vec2(0.0, -0.09);
  in.stance_side = FootSide::kRight;
  in.v_cmd_heading = Vec2(0.3, 0.0);
  mpc.solve(in);
  const LipmPlan plan_right_stance = mpc.plan();
  in.p_stance_world = Vec2(0.0, 0.09);
  in.stance_side = FootSide::kLeft;
  mpc.solve(in);
  const LipmPlan plan_left_stance = mpc.plan();

  Walk w;
  w.touchdown_at = 0.28;
  const long before = poise::test::heapAllocations();
  w.g.requestStart(FootSide::kLeft);
  int touchdowns = 0, failed_updates = 0;
  for (int i = 0; i < 6000; ++i) {
    failed_updates += !w.tickRaw();
    const GaitOutput& o = w.out;
    if (i % 10 == 0)  // a 100 Hz MPC hand-off
      w.g.applyPlan(o.swing_side == FootSide::kLeft ? plan_right_stance : plan_left_stance);
    touchdowns += o.events.touchdown;
    if (touchdowns == 8) w.g.requestStop();
  }
  const long after = poise::test::heapAllocations();
  BOOST_TEST(after == before);
  BOOST_TEST(failed_updates == 0);
  BOOST_TEST(touchdowns == 8);
  BOOST_TEST((w.out.phase == GaitPhase::kStanding));
}

BOOST_AUTO_TEST_CASE(bad_config_is_rejected_naming_the_field) {
  struct Case {
    void (*mutate)(GaitSchedulerConfig&);
    const char* field;
  };
  const Case cases[] = {
      {[](GaitSchedulerConfig& c) { c.single_support_duration = 0.05; }, "GaitSchedulerConfig.single_support_duration = 0.05"},
      {[](GaitSchedulerConfig& c) { c.double_support_duration = std::nan(""); }, "GaitSchedulerConfig.double_support_duration"},
      {[](GaitSchedulerConfig& c) { c.load_ramp_duration = 0.0; }, "GaitSchedulerConfig.load_ramp_duration = 0"},
      {[](GaitSchedulerConfig& c) { c.unload_ramp_duration = -0.1; }, "GaitSchedulerConfig.unload_ramp_duration = -0.1"},
      {[](GaitSchedulerConfig& c) { c.load_ramp_duration = 0.07; }, "GaitSchedulerConfig.load_ramp_duration = 0.07"},
      {[](GaitSchedulerConfig& c) { c.start_shift_duration = 0.01; }, "GaitSchedulerConfig.start_shift_duration = 0.01"},
      {[](GaitSchedulerConfig& c) { c.full_normal_force = 0.0; }, "GaitSchedulerConfig.full_normal_force = 0"},
      {[](GaitSchedulerConfig& c) { c.min_touchdown_fraction = 1.5; }, "GaitSchedulerConfig.min_touchdown_fraction = 1.5"},
      {[](GaitSchedulerConfig& c) { c.touchdown_tolerance = -1.0; }, "GaitSchedulerConfig.touchdown_tolerance = -1"},
      {[](GaitSchedulerConfig& c) { c.on_schedule_window = 0.2; }, "GaitSchedulerConfig.on_schedule_window = 0.2"},
      {[](GaitSchedulerConfig& c) { c.max_late_duration = 0.0; }, "GaitSchedulerConfig.max_late_duration = 0"},
      {[](GaitSchedulerConfig& c) { c.swing.apex_height = 0.0; }, "GaitSchedulerConfig.swing.apex_height = 0"},
      {[](GaitSchedulerConfig& c) { c.contact.force_off = 80.0; }, "GaitSchedulerConfig.contact.force_off = 80"},
      {[](GaitSchedulerConfig& c) { c.swing.min_retarget_time = 0.2; }, "GaitSchedulerConfig.single_support_duration = 0.3"},
  };
  for (const Case& c : cases) {
    GaitSchedulerConfig cfg;
    c.mutate(cfg);
    bool thrown = false;
    try {
      GaitScheduler g(cfg);
    } catch (const std::invalid_argument& e) {
      thrown = true;
      BOOST_TEST(std::string(e.what()).find(c.field) != std::string::npos, e.what());
      BOOST_TEST(std::string(e.what()).find("expected") != std::string::npos);
    }
    BOOST_TEST(thrown, c.field);
  }
  BOOST_CHECK_NO_THROW(GaitScheduler{GaitSchedulerConfig{}});
}
