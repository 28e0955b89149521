// Walking-command saturation: the limits derived from LipmMpcConfig; each
// component and their combinations saturated so that the periodic gait's
// steps fit the MPC's bounds (checked on the MPC's own nominal footsteps);
// the rate limit (steps, reversal, start from rest); non-finite input → zero
// with a status; no allocation; configuration errors.
#define BOOST_TEST_MODULE walk_command
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "poise/planning/lipm_mpc.hpp"
#include "poise/planning/walk_command.hpp"
#include "support/allocation_counter.hpp"

using namespace poise;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string message(const LipmMpcConfig& c) {
  try {
    WalkCommandLimits::fromMpcConfig(c);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

// The periodic gait of command c (LipmMpc's nominal footsteps): the worst
// violation of the σ-tightened bounds by either side's step (≤ 0: inside).
double periodicViolation(const WalkCommandLimits& l, const WalkCommand& c) {
  const double T = l.step_duration, w = l.step_width, phi = c.yaw_rate * T;
  const double ch = std::cos(0.5 * phi), sh = std::sin(0.5 * phi);
  const double dx = T * c.forward, dy = T * c.lateral;  // the centre's move in the heading frame
  double worst = -1e9;
  for (int s : {1, -1}) {
    // foot k − 1 at heading 0, side −s; foot k at heading φ, side s; centre moved by R(φ/2)(dx, dy)
    const double px = ch * dx - sh * dy + s * 0.5 * w * -std::sin(phi);
    const double py = sh * dx + ch * dy + s * 0.5 * w * std::cos(phi) + s * 0.5 * w;
    const double lat = s * py;
    worst = std::max({worst, std::abs(px) - l.forward_reach, (w - l.inward_reach) - lat, lat - (w + l.outward_reach)});
  }
  return worst;
}

bool same(const WalkCommand& a, const WalkCommand& b, double tol = 0.0) {
  return std::abs(a.forward - b.forward) <= tol && std::abs(a.lateral - b.lateral) <= tol &&
         std::abs(a.yaw_rate - b.yaw_rate) <= tol;
}

}  // namespace

BOOST_AUTO_TEST_CASE(limits_are_derived_from_the_mpc_configuration) {
  LipmMpcConfig cfg;  // T 0.4 s, L_max 0.25 m, w 0.18 in [0.12, 0.36] m, σ 0.8, σ_p 0.9, θ_max 0.5 rad
  const WalkCommandLimits l = WalkCommandLimits::fromMpcConfig(cfg);
  const double E_1 = std::expm1(lipmOmega(cfg.gravity, cfg.z_com) * cfg.step_duration);
  BOOST_TEST(std::abs(l.max_forward_speed - 0.8 * 0.25 / 0.4) < 1e-12);
  BOOST_TEST(std::abs(l.max_lateral_speed - 0.8 * 0.06 / 0.4) < 1e-12);
  BOOST_TEST(std::abs(l.max_yaw_rate - 0.8 * 0.5 / 0.4) < 1e-12);
  BOOST_TEST(std::abs(l.max_forward_acceleration - 0.1 * 0.25 * E_1 / 0.16) < 1e-12);
  BOOST_TEST(std::abs(l.max_lateral_acceleration - 0.2 * 0.06 * E_1 / 0.16) < 1e-12);
  BOOST_TEST(std::abs(l.max_yaw_acceleration - l.max_yaw_rate / 0.4) < 1e-12);
  // the defaults of the plain struct are these, rounded
  const WalkCommandLimits d;
  BOOST_TEST(std::abs(d.max_forward_acceleration - l.max_forward_acceleration) < 0.01);
  BOOST_TEST(std::abs(d.max_lateral_acceleration - l.max_lateral_acceleration) < 0.01);
  BOOST_TEST(std::abs(d.inward_reach - l.inward_reach) < 1e-9);
  BOOST_TEST(std::abs(d.outward_reach - l.outward_reach) < 1e-9);

  // a longer step reaches further, a longer step time less far; the gait's height enters the rates
  LipmMpcConfig longer = cfg;
  longer.max_step_length = 0.46;
  longer.step_duration = 0.5;
  const WalkCommandLimits ll = WalkCommandLimits::fromMpcConfig(longer);
  BOOST_TEST(std::abs(ll.max_forward_speed - 0.8 * 0.46 / 0.5) < 1e-12);
  BOOST_TEST(std::abs(ll.max_yaw_rate - 0.8 * 0.5 / 0.5) < 1e-12);

  // a stance so narrow that turning leaves no width between the feet: the yaw limit is lowered
  // until the turning gait fits, and the box at that limit is (just) non-empty
  LipmMpcConfig narrow = cfg;
  narrow.step_width = 0.125;
  narrow.min_step_width = 0.12;
  narrow.max_step_yaw = 1.5;
  const WalkCommandLimits ln = WalkCommandLimits::fromMpcConfig(narrow);
  BOOST_TEST(ln.max_yaw_rate < 0.8 * 1.5 / 0.4);
  double uf = 0.0, ul = 0.0;
  ln.translationBox(ln.max_yaw_rate * 0.4, uf, ul);
  BOOST_TEST(uf >= 0.0);
  BOOST_TEST(ul >= 0.0);
  BOOST_TEST(ul < 1e-9);
  ln.translationBox(ln.max_yaw_rate * 0.4 + 1e-3, uf, ul);
  BOOST_TEST(ul < 0.0);
}

BOOST_AUTO_TEST_CASE(each_component_saturates_at_its_bound) {
  const WalkCommandLimits l = WalkCommandLimits::fromMpcConfig(LipmMpcConfig{});
  struct Case {
    WalkCommand in, out;
    bool saturated;
  };
  const Case cases[] = {
      {{0.3, 0.0, 0.0}, {0.3, 0.0, 0.0}, false},  {{0.5, 0.0, 0.0}, {0.5, 0.0, 0.0}, false},
      {{1.0, 0.0, 0.0}, {0.5, 0.0, 0.0}, true},   {{5.0, 0.0, 0.0}, {0.5, 0.0, 0.0}, true},
      {{-2.0, 0.0, 0.0}, {-0.5, 0.0, 0.0}, true}, {{0.0, 0.5, 0.0}, {0.0, 0.12, 0.0}, true},
      {{0.0, -1.0, 0.0}, {0.0, -0.12, 0.0}, true}, {{0.0, 0.1, 0.0}, {0.0, 0.1, 0.0}, false},
      {{0.0, 0.0, 1.5}, {0.0, 0.0, 1.0}, true},   {{0.0, 0.0, -2.0}, {0.0, 0.0, -1.0}, true},
      {{0.0, 0.0, 0.8}, {0.0, 0.0, 0.8}, false},  {{1.0, 0.5, 0.0}, {0.5, 0.12, 0.0}, true},
  };
  for (const Case& c : cases) {
    WalkCommand out;
    const std::uint32_t st = saturateWalkCommand(l, c.in, out);
    BOOST_TEST(same(out, c.out, 1e-12), "in (" << c.in.forward << ", " << c.in.lateral << ", " << c.in.yaw_rate
                                               << ") → (" << out.forward << ", " << out.lateral << ", "
                                               << out.yaw_rate << ")");
    BOOST_TEST(st == (c.saturated ? kWalkCommandSaturated : kWalkCommandOk));
  }
}

BOOST_AUTO_TEST_CASE(combinations_saturate_to_a_turning_gait_that_fits_the_bounds) {
  const LipmMpcConfig cfg;
  const WalkCommandLimits l = WalkCommandLimits::fromMpcConfig(cfg);
  int inside = 0, moved = 0, binding = 0;
  for (double f = -2.0; f <= 5.0 + 1e-9; f += 0.25)
    for (double y = -1.0; y <= 1.0 + 1e-9; y += 0.05)
      for (double r = -2.0; r <= 2.0 + 1e-9; r += 0.2) {
        const WalkCommand in{f, y, r};
        WalkCommand out, again;
        const std::uint32_t st = saturateWalkCommand(l, in, out);
        const double v = periodicViolation(l, out);
        BOOST_TEST_REQUIRE(v <= 1e-12, "(" << f << ", " << y << ", " << r << "): " << v);
        if (v > -1e-9) ++binding;  // on the boundary: the saturation is not conservative
        // idempotent, and a reachable command passes unchanged
        BOOST_TEST_REQUIRE(saturateWalkCommand(l, out, again) == kWalkCommandOk);
        BOOST_TEST_REQUIRE(same(again, out, 1e-12));
        if (periodicViolation(l, in) <= 0.0 && std::abs(r) <= l.max_yaw_rate) {
          ++inside;
          BOOST_TEST_REQUIRE(st == kWalkCommandOk);
          BOOST_TEST_REQUIRE(same(out, in));
        } else {
          ++moved;
          BOOST_TEST_REQUIRE(st == kWalkCommandSaturated);
          BOOST_TEST_REQUIRE(std::abs(out.yaw_rate) <= l.max_yaw_rate);
        }
      }
  BOOST_TEST(inside > 50);
  BOOST_TEST(moved > 1000);
  BOOST_TEST(binding > 1000);

  // turning narrows the reach: at the fastest turn the forward speed is below the straight limit
  WalkCommand out;
  saturateWalkCommand(l, WalkCommand{5.0, 0.0, 2.0}, out);
  BOOST_TEST(out.yaw_rate == l.max_yaw_rate);
  const double phi = l.max_yaw_rate * l.step_duration;
  double uf_max = 0.0, ul_max = 0.0;
  l.translationBox(phi, uf_max, ul_max);
  BOOST_TEST(uf_max < l.max_forward_speed - 0.5 * l.step_width * std::sin(phi) / l.step_duration + 1e-12);
  // the nearest reachable command: u = R(φ/2) v on the box's forward edge
  BOOST_TEST(std::abs(std::cos(0.5 * phi) * out.forward - std::sin(0.5 * phi) * out.lateral - uf_max) < 1e-12);
  BOOST_TEST(out.forward > 0.3);
  BOOST_TEST(out.forward < l.max_forward_speed - 0.05);

  // the MPC uses the same rule: its references are the saturated command, and its nominal periodic
  // footsteps (steps 2 … N) fit the σ-tightened bounds
  LipmMpc mpc(cfg);
  for (const WalkCommand& c : {WalkCommand{5.0, 1.0, 2.0}, WalkCommand{-2.0, -1.0, -1.2}, WalkCommand{0.0, 0.6, 1.5}}) {
    LipmMpcInput in;
    in.v_com_world = Vec2(0.1, -0.05);
    in.p_stance_world = Vec2(0.0, -0.09);
    in.stance_side = FootSide::kRight;
    in.v_cmd_heading = Vec2(c.forward, c.lateral);
    in.yaw_rate_cmd = c.yaw_rate;
    mpc.solve(in);
    WalkCommand want;
    saturateWalkCommand(l, c, want);
    const LipmPlan& p = mpc.plan();
    BOOST_TEST(p.v_cmd_heading.x() == want.forward);
    BOOST_TEST(p.v_cmd_heading.y() == want.lateral);
    BOOST_TEST(p.yaw_rate_cmd == want.yaw_rate);
    for (int k = 1; k < p.nominal_world.rows(); ++k) {
      const double yaw = p.footstep_yaw[k - 1];
      const Vec2 d = (p.nominal_world.row(k) - p.nominal_world.row(k - 1)).transpose();
      const double fwd = std::cos(yaw) * d.x() + std::sin(yaw) * d.y();
      const double lat = p.footstep_side[k] * (-std::sin(yaw) * d.x() + std::cos(yaw) * d.y());
      BOOST_TEST(std::abs(fwd) <= l.forward_reach + 1e-9, "step " << k << " forward " << fwd);
      BOOST_TEST(lat >= cfg.step_width - l.inward_reach - 1e-9, "step " << k << " lateral " << lat);
      BOOST_TEST(lat <= cfg.step_width + l.outward_reach + 1e-9, "step " << k << " lateral " << lat);
    }
  }
}

BOOST_AUTO_TEST_CASE(the_limiter_ramps_at_the_derived_rates) {
  const WalkCommandLimits l = WalkCommandLimits::fromMpcConfig(LipmMpcConfig{});
  WalkCommandLimiter lim(l);
  const double dt = 0.01, a = l.max_forward_acceleration;
  // a start from rest aims at one step of acceleration
  std::uint32_t st = lim.start(WalkCommand{5.0, 0.0, 0.0});
  BOOST_TEST(st == (kWalkCommandSaturated | kWalkCommandRateLimited));
  BOOST_TEST(std::abs(lim.applied().forward - a * l.step_duration) < 1e-12);
  BOOST_TEST(lim.target().forward == 0.5);
  WalkCommand start;
  walkStartCommand(l, WalkCommand{5.0, 0.0, 0.0}, start);
  BOOST_TEST(same(start, lim.applied()));
  // then the ramp continues at a_f, to the reachable 0.5 m/s
  int n = 0;
  double prev = lim.applied().forward;
  while ((lim.update(WalkCommand{5.0, 0.0, 0.0}, dt) & kWalkCommandRateLimited) && n < 10000) {
    BOOST_TEST_REQUIRE(lim.applied().forward - prev <= a * dt + 1e-12);
    prev = lim.applied().forward;
    ++n;
  }
  BOOST_TEST(lim.applied().forward == 0.5);
  BOOST_TEST(lim.status() == kWalkCommandSaturated);
  BOOST_TEST(std::abs(n - (0.5 - a * l.step_duration) / (a * dt)) <= 1.0);
  // a reversal to −0.5 m/s takes 1.0 / a_f
  n = 0;
  while ((lim.update(WalkCommand{-0.5, 0.0, 0.0}, dt) & kWalkCommandRateLimited) && n < 10000) ++n;
  BOOST_TEST(lim.applied().forward == -0.5);
  BOOST_TEST(std::abs((n + 1) * dt - 1.0 / a) <= dt);
  // yaw: from +max to −max in two steps
  lim.reset(WalkCommand{0.0, 0.0, 1.0});
  n = 0;
  while ((lim.update(WalkCommand{0.0, 0.0, -1.0}, dt) & kWalkCommandRateLimited) && n < 10000) ++n;
  BOOST_TEST(std::abs((n + 1) * dt - 2.0 * l.step_duration) <= dt + 1e-9);
  // a combined change stays reachable at every update
  lim.reset(WalkCommand{0.5, 0.0, 0.0});
  for (int i = 0; i < 300; ++i) {
    lim.update(i < 150 ? WalkCommand{0.5, -0.5, 2.0} : WalkCommand{-2.0, 1.0, -2.0}, dt);
    BOOST_TEST_REQUIRE(periodicViolation(l, lim.applied()) <= 1e-12, "update " << i);
    BOOST_TEST_REQUIRE(std::abs(lim.applied().yaw_rate) <= l.max_yaw_rate);
  }
  // a lowered rate (a caller's) is used
  WalkCommandLimits slow = l;
  slow.max_forward_acceleration = 0.1;
  WalkCommandLimiter ls(slow);
  ls.update(WalkCommand{0.5, 0.0, 0.0}, 0.5);
  BOOST_TEST(std::abs(ls.applied().forward - 0.05) < 1e-12);
}

BOOST_AUTO_TEST_CASE(non_finite_input_is_zero_with_a_status) {
  const WalkCommandLimits l = WalkCommandLimits::fromMpcConfig(LipmMpcConfig{});
  for (const WalkCommand& c : {WalkCommand{kNaN, 0.0, 0.0}, WalkCommand{0.3, kInf, 0.0}, WalkCommand{0.3, 0.0, -kInf},
                               WalkCommand{kNaN, kNaN, kNaN}}) {
    WalkCommand out{1.0, 1.0, 1.0};
    BOOST_TEST(saturateWalkCommand(l, c, out) == kWalkCommandInvalid);
    BOOST_TEST(same(out, WalkCommand{}));
    WalkCommand s{1.0, 1.0, 1.0};
    BOOST_TEST((walkStartCommand(l, c, s) & kWalkCommandInvalid) != 0u);
    BOOST_TEST(same(s, WalkCommand{}));
  }
  // walking, a non-finite command ramps to standing still (a jump to zero from 0.5 m/s is not safe)
  WalkCommandLimiter lim(l);
  lim.reset(WalkCommand{0.4, 0.0, 0.5});
  const std::uint32_t st = lim.update(WalkCommand{kNaN, 0.1, 0.0}, 0.01);
  BOOST_TEST(st == (kWalkCommandInvalid | kWalkCommandRateLimited));
  BOOST_TEST(same(lim.target(), WalkCommand{}));
  BOOST_TEST(std::abs(lim.applied().forward - (0.4 - 0.01 * l.max_forward_acceleration)) < 1e-12);
  for (int i = 0; i < 1000; ++i) lim.update(WalkCommand{kNaN, 0.0, 0.0}, 0.01);
  BOOST_TEST(same(lim.applied(), WalkCommand{}));
  // a non-finite or non-positive dt does not move the command
  lim.reset(WalkCommand{0.2, 0.0, 0.0});
  lim.update(WalkCommand{0.5, 0.0, 0.0}, kNaN);
  lim.update(WalkCommand{0.5, 0.0, 0.0}, -1.0);
  BOOST_TEST(lim.applied().forward == 0.2);
  // reset saturates too
  lim.reset(WalkCommand{9.0, kNaN, 0.0});
  BOOST_TEST(same(lim.applied(), WalkCommand{}));
  lim.reset(WalkCommand{9.0, 0.0, 0.0});
  BOOST_TEST(lim.applied().forward == 0.5);
}

BOOST_AUTO_TEST_CASE(saturation_and_rate_limit_do_not_allocate) {
  const WalkCommandLimits l = WalkCommandLimits::fromMpcConfig(LipmMpcConfig{});
  WalkCommandLimiter lim(l);
  WalkCommand out;
  double sink = 0.0;
  const long before = poise::test::heapAllocations();
  lim.start(WalkCommand{2.0, -0.4, 1.1});
  for (int i = 0; i < 1000; ++i) {
    const WalkCommand c{std::sin(0.01 * i) * 4.0, std::cos(0.013 * i), i % 97 == 0 ? kNaN : 2.0 * std::sin(0.007 * i)};
    saturateWalkCommand(l, c, out);
    walkStartCommand(l, c, out);
    lim.update(c, 0.01);
    sink += out.forward + lim.applied().lateral;
  }
  lim.reset();
  const long after = poise::test::heapAllocations();
  BOOST_TEST(after == before);
  BOOST_TEST(std::isfinite(sink));
}

BOOST_AUTO_TEST_CASE(bad_configuration_names_the_field_and_range) {
  LipmMpcConfig c;
  c.command_saturation = 0.9;  // = planned_step_fraction: no reach left to change the command
  std::string m = message(c);
  BOOST_TEST(m.find("LipmMpcConfig.command_saturation = 0.9") != std::string::npos, m);
  BOOST_TEST(m.find("planned_step_fraction = 0.9") != std::string::npos, m);
  c = LipmMpcConfig{};
  c.max_step_yaw = 0.0;
  m = message(c);
  BOOST_TEST(m.find("max_step_yaw = 0") != std::string::npos, m);
  BOOST_TEST(message(LipmMpcConfig{}).empty());
  BOOST_CHECK_THROW(LipmMpc{c}, std::invalid_argument);

  WalkCommandLimits l = WalkCommandLimits::fromMpcConfig(LipmMpcConfig{});
  l.max_forward_acceleration = -1.0;
  try {
    WalkCommandLimiter bad(l);
    BOOST_FAIL("no throw");
  } catch (const std::invalid_argument& e) {
    m = e.what();
  }
  BOOST_TEST(m.find("WalkCommandLimits.max_forward_acceleration = -1") != std::string::npos, m);
  BOOST_TEST(m.find("(0, 1e4]") != std::string::npos, m);
  l = WalkCommandLimits{};
  l.inward_reach = 0.2;  // more than the nominal width: the feet would cross
  BOOST_CHECK_THROW(l.validate(), std::invalid_argument);
}
