// LipmMpc: the exact discretization and in-step solution against an RK4
// integration of c̈ = ω²(c − p); the QP optimum against an independent
// least-squares solution in footstep coordinates (Eigen LDLT); reachability
// constraints respected and saturated exactly at their bounds; warm start
// against cold start; zero allocations per solve; configuration errors; the
// closed-loop walk at 0.48 m/s (periodic plan, mean speed = the command).
#define BOOST_TEST_MODULE lipm_mpc
#include <boost/test/unit_test.hpp>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <vector>
#include <stdexcept>
#include <string>

#include "poise/planning/lipm_mpc.hpp"
#include "support/allocation_counter.hpp"

using namespace poise;

namespace {

const double kOmega = lipmOmega(9.81, 0.85);

// RK4 of x = (c, ċ), ẍ = ω²(c − p), p held, from x0 over t.
Vec2 rk4(double omega, Vec2 x, double p, double t, int steps = 4000) {
  const double h = t / steps;
  auto f = [&](const Vec2& s) { return Vec2(s[1], omega * omega * (s[0] - p)); };
  for (int i = 0; i < steps; ++i) {
    const Vec2 k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

// A simulated LIPM walker driven by the MPC in closed loop: re-solve every
// `dt` (a 50 Hz MPC), the CoM integrated exactly, the stance switching to the
// first planned footstep at the end of each step.
// It starts at rest in x above the right foot, on the lateral sway orbit of
// w = 0.18 m in y (ẏ = ω (w/2) tanh(ωT/2) towards the stance foot).
struct Walker {
  Vec2 c{0.0, 0.0}, v{0.0, -kOmega * 0.09 * std::tanh(0.5 * kOmega * 0.4)}, p_stance{0.0, -0.09};
  FootSide side{FootSide::kRight};
  double yaw{0.0};
  int tick_in_step{0};
  int ticks_per_step{20};
  long steps_taken{0};

  LipmMpcInput input(const LipmMpc& mpc, const Vec2& v_cmd) const {
    LipmMpcInput in;
    in.c_com_world = c;
    in.v_com_world = v;
    in.p_stance_world = p_stance;
    in.stance_side = side;
    in.stance_yaw = yaw;
    in.time_remaining = mpc.config().step_duration * (ticks_per_step - tick_in_step) / ticks_per_step;
    in.v_cmd_heading = v_cmd;
    return in;
  }
  // one MPC period: solve, then integrate the CoM for dt
  LipmMpcStatus tick(LipmMpc& mpc, const Vec2& v_cmd) {
    const LipmMpcStatus st = mpc.solve(input(mpc, v_cmd));
    const double dt = mpc.config().step_duration / ticks_per_step;
    for (int a = 0; a < 2; ++a) {
      const Vec2 x = lipmInStep(mpc.omega(), Vec2(c[a], v[a]), p_stance[a], dt);
      c[a] = x[0];
      v[a] = x[1];
    }
    if (++tick_in_step == ticks_per_step) {
      p_stance = mpc.plan().footsteps_world.row(0).transpose();
      side = side == FootSide::kLeft ? FootSide::kRight : FootSide::kLeft;
      tick_in_step = 0;
      ++steps_taken;
    }
    return st;
  }
};

// Largest violation of the reachability constraints by a plan (≤ 0: respected);
// steps after the first are planned within planned_step_fraction × L_max.
double maxViolation(const LipmMpcConfig& cfg, const LipmPlan& plan, double stance_yaw) {
  double worst = -1e9;
  Vec2 prev = plan.p_stance_world;
  for (int k = 0; k < plan.footsteps_world.rows(); ++k) {
    const double yaw = k == 0 ? stance_yaw : plan.footstep_yaw[k - 1];
    const Vec2 d = plan.footsteps_world.row(k).transpose() - prev;
    const double fwd = std::cos(yaw) * d.x() + std::sin(yaw) * d.y();
    const double lat = plan.footstep_side[k] * (-std::sin(yaw) * d.x() + std::cos(yaw) * d.y());
    const double L = k == 0 ? cfg.max_step_length : cfg.planned_step_fraction * cfg.max_step_length;
    worst = std::max({worst, std::abs(fwd) - L, cfg.min_step_width - lat, lat - cfg.max_step_width});
    prev = plan.footsteps_world.row(k).transpose();
  }
  return worst;
}

}  // namespace

BOOST_AUTO_TEST_CASE(discretization_matches_the_continuous_lipm) {
  const double T = 0.4;
  const Mat2 A = lipmA(kOmega, T);
  const Vec2 B = lipmB(kOmega, T);
  const Vec2 a0 = rk4(kOmega, Vec2(1.0, 0.0), 0.0, T), a1 = rk4(kOmega, Vec2(0.0, 1.0), 0.0, T);
  const Vec2 b = rk4(kOmega, Vec2(0.0, 0.0), 1.0, T);
  BOOST_TEST((A.col(0) - a0).norm() < 1e-9);
  BOOST_TEST((A.col(1) - a1).norm() < 1e-9);
  BOOST_TEST((B - b).norm() < 1e-9);
  // a generic state and ZMP, and the in-step solution along the step
  const Vec2 x0(0.03, 0.41);
  const double p = 0.12;
  BOOST_TEST((A * x0 + B * p - rk4(kOmega, x0, p, T)).norm() < 1e-9);
  for (double t : {0.0, 0.013, 0.1, 0.25, 0.4}) {
    const Vec2 ref = t == 0.0 ? x0 : rk4(kOmega, x0, p, t);
    BOOST_TEST((lipmInStep(kOmega, x0, p, t) - ref).norm() < 1e-9, "t = " << t);
    BOOST_TEST((lipmA(kOmega, t) * x0 + lipmB(kOmega, t) * p - ref).norm() < 1e-9, "t = " << t);
  }
}

BOOST_AUTO_TEST_CASE(bad_configuration_names_the_field_and_range) {
  auto message = [](LipmMpcConfig c) -> std::string {
    try {
      LipmMpc mpc(c);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  LipmMpcConfig c;
  c.z_com = -0.85;
  std::string m = message(c);
  BOOST_TEST(m.find("LipmMpcConfig.z_com = -0.85") != std::string::npos, m);
  BOOST_TEST(m.find("(0, 5]") != std::string::npos, m);
  c = LipmMpcConfig{};
  c.horizon_steps = 0;
  m = message(c);
  BOOST_TEST(m.find("horizon_steps = 0") != std::string::npos, m);
  c = LipmMpcConfig{};
  c.step_width = 0.5;  // outside [0.12, 0.36]
  m = message(c);
  BOOST_TEST(m.find("step_width = 0.5") != std::string::npos, m);
  BOOST_TEST(m.find("[0.12, 0.36]") != std::string::npos, m);
  c = LipmMpcConfig{};
  c.max_step_length = std::nan("");
  BOOST_TEST(message(c).find("max_step_length") != std::string::npos);
  BOOST_TEST(message(LipmMpcConfig{}).empty());
}

// The unconstrained optimum (bounds far away) against the least-squares
// problem written directly in footstep coordinates: the tracked velocities by
// forward simulation with lipmA / lipmB, solved by LDLT on the normal
// equations. N = 4 keeps those normal equations well conditioned (the MPC
// itself works in DCM coordinates).
BOOST_AUTO_TEST_CASE(qp_optimum_matches_an_independent_least_squares_solution) {
  for (VelocityCost cost : {VelocityCost::kStepAverage, VelocityCost::kBoundary}) {
    LipmMpcConfig cfg;
    cfg.horizon_steps = 4;
    cfg.max_step_length = 10.0;
    cfg.step_width = 0.5;
    cfg.min_step_width = 1e-3;
    cfg.max_step_width = 10.0;
    cfg.velocity_cost = cost;
    cfg.r_zmp = 5.0;  // the boundary-velocity cost would pull the feet together otherwise
    LipmMpc mpc(cfg);
    LipmMpcInput in;
    in.c_com_world = Vec2(0.02, -0.05);
    in.v_com_world = Vec2(0.3, 0.1);
    in.p_stance_world = Vec2(0.05, -0.09);
    in.stance_side = FootSide::kRight;
    in.time_remaining = 0.27;
    in.v_cmd_heading = Vec2(0.4, 0.05);
    BOOST_TEST_REQUIRE(static_cast<int>(mpc.solve(in)) == static_cast<int>(LipmMpcStatus::kSolved));
    const LipmPlan& plan = mpc.plan();
    BOOST_TEST(maxViolation(cfg, plan, 0.0) < -1e-3);  // no constraint active

    const int N = cfg.horizon_steps;
    const double T = cfg.step_duration, w = mpc.omega();
    for (int a = 0; a < 2; ++a) {
      // tracked velocities v(p) for the footsteps p of this axis
      auto velocities = [&](const VecX& p) {
        VecX v(N);
        Vec2 x = lipmA(w, in.time_remaining) * Vec2(in.c_com_world[a], in.v_com_world[a]) +
                 lipmB(w, in.time_remaining) * in.p_stance_world[a];
        for (int k = 0; k < N; ++k) {
          const Vec2 next = lipmA(w, T) * x + lipmB(w, T) * p[k];
          v[k] = cost == VelocityCost::kStepAverage ? (next[0] - x[0]) / T : next[1];
          x = next;
        }
        return v;
      };
      const VecX v0 = velocities(VecX::Zero(N));
      MatX J(N, N);
      for (int j = 0; j < N; ++j) J.col(j) = velocities(VecX::Unit(N, j)) - v0;
      VecX v_ref(N), p_ref(N);
      for (int k = 0; k < N; ++k) {
        v_ref[k] = in.v_cmd_heading[a];
        p_ref[k] = plan.nominal_world(k, a);
      }
      // min Q |J p + v0 − v_ref|² + R |p − p_ref|²
      const MatX H = cfg.q_velocity * J.transpose() * J + cfg.r_zmp * MatX::Identity(N, N);
      const VecX rhs = cfg.q_velocity * J.transpose() * (v_ref - v0) + cfg.r_zmp * p_ref;
      const VecX p_star = H.ldlt().solve(rhs);
      const VecX p_mpc = plan.footsteps_world.col(a);
      BOOST_TEST((p_mpc - p_star).norm() < 1e-7, "axis " << a << " cost " << int(cost) << ": " << p_mpc.transpose()
                                                         << " vs " << p_star.transpose());
      // and the predicted CoM velocities at the boundaries are the forward simulation's
      Vec2 x = lipmA(w, in.time_remaining) * Vec2(in.c_com_world[a], in.v_com_world[a]) +
               lipmB(w, in.time_remaining) * in.p_stance_world[a];
      for (int k = 0; k <= N; ++k) {
        if (k > 0) x = lipmA(w, T) * x + lipmB(w, T) * p_star[k - 1];
        BOOST_TEST(std::abs(plan.com_position_world(k, a) - x[0]) < 1e-6);
        BOOST_TEST(std::abs(plan.com_velocity_world(k, a) - x[1]) < 1e-6);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(nominal_footsteps_alternate_and_follow_the_command) {
  LipmMpc mpc(LipmMpcConfig{});
  LipmMpcInput in;
  in.c_com_world = Vec2(1.0, 0.0);
  in.v_com_world = Vec2(0.3, -0.1);
  in.p_stance_world = Vec2(1.0, -0.09);
  in.stance_side = FootSide::kRight;
  in.time_remaining = 0.25;
  in.v_cmd_heading = Vec2(0.48, 0.0);
  mpc.solve(in);
  const LipmPlan& plan = mpc.plan();
  // anchored at the DCM at the end of the stance step: ξ_1 − p_ref,1 = b
  const double w = mpc.omega(), h = 0.5 * w * 0.4;
  Vec2 xi;
  for (int a = 0; a < 2; ++a) {
    const Vec2 x1 = lipmInStep(w, Vec2(in.c_com_world[a], in.v_com_world[a]), in.p_stance_world[a], 0.25);
    xi[a] = x1[0] + x1[1] / w;
  }
  BOOST_TEST(std::abs(xi.x() - plan.nominal_world(0, 0) - 0.5 * 0.192 * (1.0 / std::tanh(h) - 1.0)) < 1e-12);
  BOOST_TEST(std::abs(xi.y() - plan.nominal_world(0, 1) + 0.09 * (1.0 - std::tanh(h))) < 1e-12);  // s_1 = +1
  for (int k = 0; k < 10; ++k) {
    if (k > 0) {
      BOOST_TEST(std::abs(plan.nominal_world(k, 0) - plan.nominal_world(k - 1, 0) - 0.48 * 0.4) < 1e-12);
      BOOST_TEST(std::abs(plan.nominal_world(k, 1) - plan.nominal_world(k - 1, 1) - (k % 2 == 0 ? 0.18 : -0.18)) < 1e-12);
    }
    BOOST_TEST(plan.footstep_side[k] == (k % 2 == 0 ? 1 : -1));
  }
  // an unreachable command is saturated to L_max / T_s for the references
  in.v_cmd_heading = Vec2(2.0, 0.0);
  mpc.solve(in);
  BOOST_TEST(std::abs(mpc.plan().v_cmd_heading.x() - 0.8 * 0.25 / 0.4) < 1e-12);  // σ L_max / T_s
  BOOST_TEST(std::abs(mpc.plan().nominal_world(3, 0) - mpc.plan().nominal_world(2, 0) - 0.8 * 0.25) < 1e-12);
  // turning: the nominal headings advance by ω_z T_s per step
  in.v_cmd_heading = Vec2(0.3, 0.0);
  in.yaw_rate_cmd = 0.5;
  BOOST_TEST(static_cast<int>(mpc.solve(in)) == static_cast<int>(LipmMpcStatus::kSolved));
  BOOST_TEST(std::abs(mpc.plan().footstep_yaw[3] - 4 * 0.5 * 0.4) < 1e-12);
  BOOST_TEST(maxViolation(mpc.config(), mpc.plan(), 0.0) < 1e-7);
}

// 0.48 m/s from rest, MPC at 50 Hz: after the start-up the gait is periodic
// and its mean CoM speed is the command (the default L_max = 0.25 m reaches it).
BOOST_AUTO_TEST_CASE(steady_command_walks_periodically_at_the_commanded_speed) {
  LipmMpc mpc(LipmMpcConfig{});
  Walker walker;
  const Vec2 v_cmd(0.48, 0.0);
  std::vector<double> c_x, c_y, foot_x;  // at the step boundaries
  int failures = 0;
  while (walker.steps_taken < 30) {
    const long before = walker.steps_taken;
    failures += walker.tick(mpc, v_cmd) != LipmMpcStatus::kSolved;
    BOOST_TEST_REQUIRE(maxViolation(mpc.config(), mpc.plan(), 0.0) < 1e-7);
    if (walker.steps_taken != before) {
      c_x.push_back(walker.c.x());
      c_y.push_back(walker.c.y());
      foot_x.push_back(walker.p_stance.x());
    }
  }
  BOOST_TEST(failures == 0);
  // the last 10 steps: mean speed and step length
  const int n = static_cast<int>(c_x.size());
  const double speed = (c_x[n - 1] - c_x[n - 11]) / (10 * 0.4);
  BOOST_TEST(std::abs(speed - 0.48) < 0.01 * 0.48, "mean speed " << speed);
  const double lateral_speed = (c_y[n - 1] - c_y[n - 11]) / (10 * 0.4);
  BOOST_TEST(std::abs(lateral_speed) < 1e-3, "lateral " << lateral_speed);
  for (int k = n - 10; k < n; ++k)
    BOOST_TEST(std::abs(foot_x[k] - foot_x[k - 1] - 0.192) < 1e-3, "step " << k << ": " << foot_x[k] - foot_x[k - 1]);
  // the plan itself is periodic: equal planned steps, predicted CoM at 0.48 m/s
  const LipmPlan& plan = mpc.plan();
  for (int k = 1; k < 6; ++k)
    BOOST_TEST(std::abs(plan.footsteps_world(k, 0) - plan.footsteps_world(k - 1, 0) - 0.192) < 1e-3);
  const double planned_speed = (plan.com_position_world(6, 0) - plan.com_position_world(0, 0)) / (6 * 0.4);
  BOOST_TEST(std::abs(planned_speed - 0.48) < 0.01 * 0.48, "planned " << planned_speed);
}

// Above what L_max allows (0.8 m/s needs 0.32 m steps): the references are
// saturated to σ L_max / T_s and the gait settles at σ L_max steps, every plan
// solved and inside the bounds. A push in steady walking asks for a step
// beyond L_max: the forward row is active and the step lands exactly on the
// bound, then the gait recovers. A lateral over-command keeps the inner step
// at or above w_min.
BOOST_AUTO_TEST_CASE(reachability_is_respected_and_saturates_exactly_at_the_bound) {
  LipmMpcConfig cfg;
  LipmMpc mpc(cfg);
  Walker walker;
  int failures = 0;
  while (walker.steps_taken < 15) {
    failures += walker.tick(mpc, Vec2(0.8, 0.0)) != LipmMpcStatus::kSolved;
    BOOST_TEST_REQUIRE(maxViolation(cfg, mpc.plan(), 0.0) < 1e-7);
  }
  BOOST_TEST(failures == 0);
  const LipmPlan& plan = mpc.plan();
  Vec2 prev = plan.p_stance_world;
  for (int k = 0; k < 5; ++k) {
    const double step = plan.footsteps_world(k, 0) - prev.x();
    BOOST_TEST(std::abs(step - cfg.command_saturation * cfg.max_step_length) < 1e-4, "step " << k << " = " << step);
    prev = plan.footsteps_world.row(k).transpose();
  }

  // steady 0.48 m/s, then +0.08 m/s of CoM velocity mid-step
  LipmMpc push_mpc(cfg);
  Walker pushed;
  while (pushed.steps_taken < 20) pushed.tick(push_mpc, Vec2(0.48, 0.0));
  for (int i = 0; i < 10; ++i) pushed.tick(push_mpc, Vec2(0.48, 0.0));
  pushed.v.x() += 0.08;
  BOOST_TEST(static_cast<int>(pushed.tick(push_mpc, Vec2(0.48, 0.0))) == static_cast<int>(LipmMpcStatus::kSolved));
  const LipmPlan& pp = push_mpc.plan();
  BOOST_TEST(std::abs(pp.footsteps_world(0, 0) - pp.p_stance_world.x() - cfg.max_step_length) < 1e-6,
             "step after the push " << pp.footsteps_world(0, 0) - pp.p_stance_world.x());
  BOOST_TEST(maxViolation(cfg, pp, 0.0) < 1e-7);
  failures = 0;
  const long after_push = pushed.steps_taken;
  while (pushed.steps_taken < after_push + 15) failures += pushed.tick(push_mpc, Vec2(0.48, 0.0)) != LipmMpcStatus::kSolved;
  BOOST_TEST(failures == 0);
  const double step = push_mpc.plan().footsteps_world(1, 0) - push_mpc.plan().footsteps_world(0, 0);
  BOOST_TEST(std::abs(step - 0.192) < 2e-3, "recovered step " << step);

  LipmMpc side_mpc(cfg);
  Walker side_walker;
  while (side_walker.steps_taken < 10) {
    BOOST_TEST_REQUIRE(static_cast<int>(side_walker.tick(side_mpc, Vec2(0.0, 0.3))) ==
                       static_cast<int>(LipmMpcStatus::kSolved));
    BOOST_TEST_REQUIRE(maxViolation(cfg, side_mpc.plan(), 0.0) < 1e-7);
  }
  const LipmPlan& sp = side_mpc.plan();
  BOOST_TEST(sp.v_cmd_heading.y() == cfg.command_saturation * 0.06 / 0.4);  // (w − w_min) / T_s
  BOOST_TEST((side_walker.c.y() > 0.3));  // it walks sideways (0.135 m/s for 4 s, from rest)
}

// The same closed-loop sequence of problems (the warm MPC drives the walker,
// the cold one solves the same inputs): same answers, fewer iterations warm.
BOOST_AUTO_TEST_CASE(warm_start_takes_fewer_iterations_than_cold) {
  LipmMpcConfig warm_cfg, cold_cfg;
  cold_cfg.warm_start = false;
  LipmMpc warm(warm_cfg), cold(cold_cfg);
  Walker walker;
  long warm_iter = 0, cold_iter = 0;
  double max_diff = 0.0;
  const Vec2 v_cmd(0.8, 0.05);  // over-command: saturated references, active rows in the start-up
  for (int i = 0; i < 200; ++i) {
    BOOST_TEST_REQUIRE(static_cast<int>(cold.solve(walker.input(cold, v_cmd))) ==
                       static_cast<int>(LipmMpcStatus::kSolved));
    BOOST_TEST_REQUIRE(static_cast<int>(walker.tick(warm, v_cmd)) == static_cast<int>(LipmMpcStatus::kSolved));
    warm_iter += warm.plan().qp_iterations;
    cold_iter += cold.plan().qp_iterations;
    max_diff = std::max(max_diff, (warm.plan().footsteps_world - cold.plan().footsteps_world).cwiseAbs().maxCoeff());
  }
  BOOST_TEST_MESSAGE("iterations over 200 solves: warm " << warm_iter << ", cold " << cold_iter);
  BOOST_TEST(2 * warm_iter < cold_iter);
  BOOST_TEST(max_diff < 1e-4);  // 0.1 mm: ProxQP's duality-gap tolerance (1e-7) bounds the agreement
}

// The closed-loop sequence: step switches (warm-start shifts), a command
// change into saturation, a turning command. (Known limit, not ours: ProxQP
// 0.8's LDLT row insertion evaluates an Eigen expression into a heap
// temporary when several rows enter the active set at once; seen once, after
// feeding a 2 s-old state with a new turning command.)
BOOST_AUTO_TEST_CASE(zero_allocations_per_solve) {
  LipmMpc mpc(LipmMpcConfig{});
  Walker walker;
  walker.tick(mpc, Vec2(0.48, 0.0));  // the first solve outside the count
  Vec2 c, v, p;
  const long before = poise::test::heapAllocations();
  for (int i = 0; i < 100; ++i) walker.tick(mpc, Vec2(i < 50 ? 0.48 : 0.9, 0.0));  // 5 steps (shifts), saturation
  LipmMpcInput turning = walker.input(mpc, Vec2(0.3, 0.1));
  turning.yaw_rate_cmd = 0.4;
  mpc.solve(turning);
  mpc.plan().sample(0.3, c, v, p);
  const long after = poise::test::heapAllocations();
  BOOST_TEST(after == before);
  BOOST_TEST(static_cast<int>(mpc.plan().status) == static_cast<int>(LipmMpcStatus::kSolved));
}

BOOST_AUTO_TEST_CASE(bad_input_and_failed_solves_give_a_finite_safe_plan) {
  LipmMpcConfig cfg;
  LipmMpc mpc(cfg);
  Walker walker;
  for (int i = 0; i < 30; ++i) walker.tick(mpc, Vec2(0.48, 0.0));
  const auto kept = mpc.plan().footsteps_world;
  LipmMpcInput bad = walker.input(mpc, Vec2(0.48, 0.0));
  bad.v_com_world.x() = std::nan("");
  BOOST_TEST(static_cast<int>(mpc.solve(bad)) == static_cast<int>(LipmMpcStatus::kInvalidInput));
  BOOST_TEST((mpc.plan().footsteps_world - kept).norm() == 0.0);

  cfg.qp_max_iter = 1;  // cannot converge: the projected nominal footsteps
  LipmMpc starved(cfg);
  LipmMpcInput in = walker.input(starved, Vec2(0.9, 0.0));
  in.v_com_world.x() += 0.5;
  BOOST_TEST(static_cast<int>(starved.solve(in)) == static_cast<int>(LipmMpcStatus::kNotConverged));
  const LipmPlan& plan = starved.plan();
  BOOST_TEST(plan.footsteps_world.allFinite());
  BOOST_TEST(plan.com_position_world.allFinite());
  BOOST_TEST(maxViolation(cfg, plan, 0.0) < 1e-9);
  BOOST_TEST(std::abs(plan.footsteps_world(0, 0) - plan.p_stance_world.x() - cfg.max_step_length) < 1e-12);
}

BOOST_AUTO_TEST_CASE(plan_sample_is_the_in_step_solution_and_continuous) {
  LipmMpc mpc(LipmMpcConfig{});
  Walker walker;
  for (int i = 0; i < 45; ++i) walker.tick(mpc, Vec2(0.48, 0.0));
  const LipmPlan& plan = mpc.plan();
  Vec2 c, v, p, c2, v2, p2;
  plan.sample(0.0, c, v, p);
  BOOST_TEST((c - plan.c_com_world).norm() < 1e-12);
  BOOST_TEST((p - plan.p_stance_world).norm() < 1e-12);
  // across the first boundary: continuous CoM, the ZMP jumps to footstep 1
  plan.sample(plan.time_remaining - 1e-9, c, v, p);
  plan.sample(plan.time_remaining + 1e-9, c2, v2, p2);
  BOOST_TEST((c - c2).norm() < 1e-8);
  BOOST_TEST((v - v2).norm() < 1e-7);
  BOOST_TEST((p2 - plan.footsteps_world.row(0).transpose()).norm() < 1e-12);
  BOOST_TEST((c2 - plan.com_position_world.row(0).transpose()).norm() < 1e-8);
  // in step 3, the in-step solution from boundary 2
  const double t = plan.time_remaining + 2 * 0.4 + 0.15;
  plan.sample(t, c, v, p);
  for (int a = 0; a < 2; ++a) {
    const Vec2 x = rk4(plan.omega, Vec2(plan.com_position_world(2, a), plan.com_velocity_world(2, a)),
                       plan.footsteps_world(2, a), 0.15);
    BOOST_TEST(std::abs(c[a] - x[0]) < 1e-9);
    BOOST_TEST(std::abs(v[a] - x[1]) < 1e-9);
  }
}
