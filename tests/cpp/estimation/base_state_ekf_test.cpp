// BaseStateEkf on synthetic, deterministic data (fixed seeds, no simulator):
// standing still, a swaying base with exact IMU readings + noise + biases, a
// walking contact schedule (swing foot released and re-acquired, impact
// window), initialization from the first frame, non-finite inputs, covariance
// repair, config validation and zero heap allocation in the per-tick methods.
#define BOOST_TEST_MODULE base_state_ekf
#include <boost/test/unit_test.hpp>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <new>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>

#include "poise/estimation/base_state_ekf.hpp"
#include "poise/estimation/so3.hpp"

#include "support/allocation_counter.hpp"  // counts malloc (Eigen) and operator new

namespace poise {
// Lets BOOST_TEST print results by name.
std::ostream& operator<<(std::ostream& os, EkfResult r) { return os << to_string(r); }
}  // namespace poise

using namespace poise;

namespace {

constexpr double kDt = 1e-3;
constexpr double kDeg = M_PI / 180.0;
constexpr double kG = 9.81;

// ---- analytic ground truth --------------------------------------------------
struct Truth {
  Vec3 p{Vec3::Zero()}, v{Vec3::Zero()}, a{Vec3::Zero()};  // base, world
  Mat3 R{Mat3::Identity()};                               // R_world_base
  Vec3 w_base{Vec3::Zero()};                              // angular velocity, base frame
  BaseStateEkf::Feet foot{{Vec3::Zero(), Vec3::Zero()}};  // world
  BaseStateEkf::FootFlags contact{{true, true}};
};
using TruthFn = std::function<Truth(double)>;

// x(t) = A sin(ω t + φ) and its two derivatives.
struct Sine {
  double amp{0.0}, freq_hz{0.0}, phase{0.0}, offset{0.0};
  double x(double t) const { return offset + amp * std::sin(w() * t + phase); }
  double dx(double t) const { return amp * w() * std::cos(w() * t + phase); }
  double ddx(double t) const { return -amp * w() * w() * std::sin(w() * t + phase); }
  double w() const { return 2.0 * M_PI * freq_hz; }
};

// ZYX Euler angles (roll φ, pitch θ, yaw ψ): R = Rz(ψ) Ry(θ) Rx(φ) and the
// body rate ω_b = [φ̇ − ψ̇ sθ;  θ̇ cφ + ψ̇ cθ sφ;  −θ̇ sφ + ψ̇ cθ cφ].
void setOrientation(Truth& tr, double r, double p, double y, double dr, double dp, double dy) {
  tr.R = (Eigen::AngleAxisd(y, Vec3::UnitZ()) * Eigen::AngleAxisd(p, Vec3::UnitY()) *
          Eigen::AngleAxisd(r, Vec3::UnitX())).toRotationMatrix();
  tr.w_base = Vec3(dr - dy * std::sin(p), dp * std::cos(r) + dy * std::cos(p) * std::sin(r),
                   -dp * std::sin(r) + dy * std::cos(p) * std::cos(r));
}

// ---- sensors ---------------------------------------------------------------
// White noise of an industrial MEMS IMU at datasheet-like levels (gyro
// 3e-4 rad/s/√Hz ≈ 1°/√h, accel 3e-3 m/s²/√Hz ≈ 300 µg/√Hz); the filter is
// configured with the same densities (EkfConfig's inflated defaults are for
// unmodelled real-world errors, absent here).
struct SensorNoise {
  double gyro_density{3e-4}, accel_density{3e-3};  // per √Hz (per-sample σ = density/√dt)
  double kin_std{1e-3};                             // per-sample σ of s_i [m]
  Vec3 gyro_bias{Vec3::Zero()}, accel_bias{Vec3::Zero()};  // IMU frame
  Mat3 R_base_imu{Mat3::Identity()};
};

class Sensors {
 public:
  Sensors(const SensorNoise& n, unsigned seed) : n_(n), rng_(seed) {}
  // The IMU sample for the tick ending at t: exact rates at the mid-point of
  // the tick (an IMU averaging over its sample period) plus noise and bias.
  ImuSample imu(const TruthFn& truth, double t) {
    const Truth tr = truth(t - 0.5 * kDt);
    const Mat3 Rib = n_.R_base_imu.transpose();
    ImuSample s;
    s.gyro = Rib * tr.w_base + n_.gyro_bias + noise(n_.gyro_density / std::sqrt(kDt));
    s.accel = Rib * (tr.R.transpose() * (tr.a - Vec3(0, 0, -kG))) + n_.accel_bias +
              noise(n_.accel_density / std::sqrt(kDt));
    return s;
  }
  BaseStateEkf::FootMeasurements kinematics(const Truth& tr) {
    BaseStateEkf::FootMeasurements m;
    for (int i = 0; i < 2; ++i) {
      m[i].p_foot_base = tr.R.transpose() * (tr.foot[i] - tr.p) + noise(n_.kin_std);
      m[i].cov = Mat3::Identity() * n_.kin_std * n_.kin_std;
      // the swing foot is measured only with measure_swing (as BalanceController does:
      // the EKF then re-anchors the released foot's mean every tick)
      m[i].valid = tr.contact[i] || measure_swing;
    }
    return m;
  }
  Vec3 noise(double std) { return Vec3(std * gauss_(rng_), std * gauss_(rng_), std * gauss_(rng_)); }
  bool measure_swing{false};

 private:
  SensorNoise n_;
  std::mt19937 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
};

EkfConfig testConfig(const SensorNoise& n) {
  EkfConfig c;
  c.gyro_noise = n.gyro_density;
  c.accel_noise = n.accel_density;
  c.kinematics_noise_floor = 1e-4;
  c.R_base_imu = n.R_base_imu;
  return c;
}

double orientationErrorDeg(const Mat3& R_est, const Mat3& R_true) {
  return so3::log(R_est.transpose() * R_true).norm() / kDeg;
}

// Tilt error: angle between the estimated and the true gravity direction seen
// from the base (roll/pitch; excludes the yaw, which no IMU + leg-kinematics
// filter can observe in absolute terms).
double tiltErrorDeg(const Mat3& R_est, const Mat3& R_true) {
  const Vec3 a = R_est.row(2).transpose(), b = R_true.row(2).transpose();
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

bool symmetricPositiveDefinite(const BaseStateEkf::StateCov& P) {
  if ((P - P.transpose()).cwiseAbs().maxCoeff() != 0.0) return false;
  Eigen::LLT<BaseStateEkf::StateCov> llt(P);
  return llt.info() == Eigen::Success;
}

struct RunStats {
  double vel_rmse{0.0}, ori_rmse_deg{0.0}, pos_rel_rmse{0.0};  // pos: base height error [m]
  double vel_max{0.0}, ori_max_deg{0.0};
  double tilt_rmse_deg{0.0}, tilt_max_deg{0.0};     // roll/pitch only
  double final_position_err{0.0};                   // |p̂ − p| at the end [m] (the unobservable gauge's drift)
  bool always_spd{true};
  int samples{0};
};

// Runs the filter from the true initial state (biases unknown = 0) over
// [0, T], errors accumulated for t ≥ t_eval. `each` sees every tick after the update.
RunStats run(BaseStateEkf& ekf, Sensors& sensors, const TruthFn& truth, double T, double t_eval,
             const std::function<void(double, const Truth&, const BaseStateEkf&)>& each = {}) {
  const Truth t0 = truth(0.0);
  ekf.reset(t0.p, t0.R, t0.v, t0.foot, Vec3::Zero(), Vec3::Zero(), t0.contact);
  RunStats s;
  double sv = 0.0, so = 0.0, sp = 0.0, st = 0.0;
  const int n = static_cast<int>(std::lround(T / kDt));
  for (int k = 1; k <= n; ++k) {
    const double t = k * kDt;
    const Truth tr = truth(t);
    ekf.setContacts(tr.contact);
    BOOST_REQUIRE(ekf.predict(sensors.imu(truth, t), kDt) == EkfResult::kOk);
    BOOST_REQUIRE(ekf.update(sensors.kinematics(tr)) == EkfResult::kOk);
    if (k % 100 == 0) s.always_spd = s.always_spd && symmetricPositiveDefinite(ekf.covariance());
    if (each) each(t, tr, ekf);
    if (t < t_eval) continue;
    const double ev = (ekf.velocity() - tr.v).norm();
    const double eo = orientationErrorDeg(ekf.rotation(), tr.R);
    const double et = tiltErrorDeg(ekf.rotation(), tr.R);
    sv += ev * ev;
    so += eo * eo;
    st += et * et;
    s.tilt_max_deg = std::max(s.tilt_max_deg, et);
    sp += std::pow(ekf.position().z() - tr.p.z(), 2);
    s.vel_max = std::max(s.vel_max, ev);
    s.ori_max_deg = std::max(s.ori_max_deg, eo);
    ++s.samples;
  }
  s.vel_rmse = std::sqrt(sv / s.samples);
  s.ori_rmse_deg = std::sqrt(so / s.samples);
  s.tilt_rmse_deg = std::sqrt(st / s.samples);
  s.pos_rel_rmse = std::sqrt(sp / s.samples);
  s.final_position_err = (ekf.position() - truth(n * kDt).p).norm();
  return s;
}

Truth standingTruth(double /*t*/) {
  Truth tr;
  tr.p = Vec3(0.0, 0.0, 0.85);
  tr.foot = {{Vec3(0.0, 0.1, 0.0), Vec3(0.0, -0.1, 0.0)}};
  return tr;
}

// Smooth sway in all six DOF, feet fixed on the ground.
Truth swayTruth(double t) {
  static const Sine px{0.02, 0.5, 0.0}, py{0.03, 0.7, 1.0}, pz{0.015, 1.1, 0.3, 0.85};
  static const Sine roll{3.0 * kDeg, 0.6, 0.0}, pitch{4.0 * kDeg, 0.4, 0.5}, yaw{5.0 * kDeg, 0.3, 0.2};
  Truth tr;
  tr.p = Vec3(px.x(t), py.x(t), pz.x(t));
  tr.v = Vec3(px.dx(t), py.dx(t), pz.dx(t));
  tr.a = Vec3(px.ddx(t), py.ddx(t), pz.ddx(t));
  setOrientation(tr, roll.x(t), pitch.x(t), yaw.x(t), roll.dx(t), pitch.dx(t), yaw.dx(t));
  tr.foot = {{Vec3(0.0, 0.1, 0.0), Vec3(0.0, -0.1, 0.0)}};
  return tr;
}

// Walking-like: 0.3 m/s forward, steps of kStep = 0.6 s (0.1 s double support,
// then 0.5 s swing of foot k % 2), lateral and vertical sway, a little roll.
constexpr double kStep = 0.6, kDouble = 0.1, kSpeed = 0.3;
double footholdX(int foot, double t) {
  // Last touchdown of `foot` at or before t: swings of foot i end at
  // (k + 1) kStep for the steps k with k % 2 == i.
  int k = static_cast<int>(std::floor(t / kStep)) - 1;  // the last step that has ended
  while (k >= 0 && k % 2 != foot) --k;
  if (k < 0) return 0.0;
  const double t_td = (k + 1) * kStep;
  return kSpeed * t_td + 0.105;
}
Truth walkTruth(double t) {
  static const Sine sway{0.04, 0.5 / kStep, 0.0}, bob{0.01, 1.0 / kStep, M_PI / 2, 0.85};
  static const Sine roll{2.0 * kDeg, 0.5 / kStep, 0.0}, pitch{1.0 * kDeg, 1.0 / kStep, 0.0};
  Truth tr;
  tr.p = Vec3(kSpeed * t, sway.x(t), bob.x(t));
  tr.v = Vec3(kSpeed, sway.dx(t), bob.dx(t));
  tr.a = Vec3(0.0, sway.ddx(t), bob.ddx(t));
  setOrientation(tr, roll.x(t), pitch.x(t), 0.0, roll.dx(t), pitch.dx(t), 0.0);
  const int k = static_cast<int>(std::floor(t / kStep));
  const double phase = t - k * kStep;
  for (int i = 0; i < 2; ++i) {
    const double y = i == 0 ? 0.1 : -0.1;
    const bool swinging = (k % 2 == i) && phase >= kDouble;
    if (!swinging) {
      tr.foot[i] = Vec3(footholdX(i, t), y, 0.0);
      tr.contact[i] = true;
    } else {
      const double s = (phase - kDouble) / (kStep - kDouble);  // 0 → 1 over the swing
      const double x0 = footholdX(i, t), x1 = kSpeed * (k + 1) * kStep + 0.105;
      const double blend = 0.5 - 0.5 * std::cos(M_PI * s);
      tr.foot[i] = Vec3(x0 + (x1 - x0) * blend, y, 0.06 * std::sin(M_PI * s));
      tr.contact[i] = false;
    }
  }
  return tr;
}

}  // namespace

// (2) Standing still: noisy IMU + kinematics, the estimate stays put.
BOOST_AUTO_TEST_CASE(standing_still_stays_put_and_covariance_converges) {
  SensorNoise noise;
  noise.gyro_bias = Vec3(0.004, -0.003, 0.002);
  noise.accel_bias = Vec3(0.02, -0.01, 0.03);
  BaseStateEkf ekf(testConfig(noise));
  Sensors sensors(noise, 1);
  Vec3 var_v_half = Vec3::Zero();
  const RunStats s = run(ekf, sensors, standingTruth, 20.0, 1.0, [&](double t, const Truth&, const BaseStateEkf& e) {
    if (std::fabs(t - 10.0) < 0.5 * kDt) var_v_half = e.covariance().diagonal().segment<3>(BaseStateEkf::kV);
  });
  std::printf("standing: vel RMSE %.5f m/s (max %.5f), tilt RMSE %.4f deg, ori RMSE %.4f deg, height RMSE %.5f m, "
              "drift |dp| %.5f m\n", s.vel_rmse, s.vel_max, s.tilt_rmse_deg, s.ori_rmse_deg, s.pos_rel_rmse,
              (ekf.position() - standingTruth(0).p).norm());
  BOOST_TEST(s.vel_rmse < 0.005);
  BOOST_TEST(s.tilt_rmse_deg < 0.15);
  BOOST_TEST(s.ori_rmse_deg < 0.3);
  BOOST_TEST((ekf.position() - standingTruth(0).p).norm() < 0.01);
  BOOST_TEST(s.always_spd);
  BOOST_TEST(symmetricPositiveDefinite(ekf.covariance()));
  const Vec3 var_v_end = ekf.covariance().diagonal().segment<3>(BaseStateEkf::kV);
  std::printf("standing: sigma_v at 10 s %.3e %.3e %.3e, at 20 s %.3e %.3e %.3e m/s\n", std::sqrt(var_v_half[0]),
              std::sqrt(var_v_half[1]), std::sqrt(var_v_half[2]), std::sqrt(var_v_end[0]), std::sqrt(var_v_end[1]),
              std::sqrt(var_v_end[2]));
  for (int k = 0; k < 3; ++k) BOOST_TEST(std::fabs(var_v_end[k] / var_v_half[k] - 1.0) < 0.05);
  BOOST_TEST(var_v_end.maxCoeff() < 1e-4);  // σ_v < 1 cm/s
  BOOST_TEST(ekf.status().covariance_repairs == 0u);
  BOOST_TEST(ekf.status().foot_updates == 2u * 20000u);
}

// (3) Swaying base with exact IMU readings, noise and biases (rotated IMU).
BOOST_AUTO_TEST_CASE(swaying_base_is_tracked_and_gyro_bias_learned) {
  SensorNoise noise;
  noise.gyro_bias = Vec3(0.01, -0.008, 0.004);  // 0.6°/s, uncalibrated
  // ~1 mg (a calibrated industrial IMU): a horizontal accel bias is
  // indistinguishable from a tilt of b/g until the base rotates enough.
  noise.accel_bias = Vec3(0.01, -0.01, 0.04);
  noise.R_base_imu = (Eigen::AngleAxisd(0.2, Vec3::UnitZ()) * Eigen::AngleAxisd(M_PI, Vec3::UnitX())).toRotationMatrix();
  BaseStateEkf ekf(testConfig(noise));
  Sensors sensors(noise, 2);
  const RunStats s = run(ekf, sensors, swayTruth, 30.0, 2.0);
  const Vec3 bg_base_true = noise.R_base_imu * noise.gyro_bias;
  const Vec3 bg_base_est = noise.R_base_imu * ekf.gyroBias();
  std::printf("sway: vel RMSE %.5f m/s (max %.5f), tilt RMSE %.4f deg (max %.4f), ori RMSE %.4f deg (max %.4f), "
              "height RMSE %.5f m\n", s.vel_rmse, s.vel_max, s.tilt_rmse_deg, s.tilt_max_deg, s.ori_rmse_deg,
              s.ori_max_deg, s.pos_rel_rmse);
  std::printf("sway: gyro bias (base) true %.5f %.5f %.5f est %.5f %.5f %.5f; accel bias est %.4f %.4f %.4f\n",
              bg_base_true.x(), bg_base_true.y(), bg_base_true.z(), bg_base_est.x(), bg_base_est.y(),
              bg_base_est.z(), ekf.accelBias().x(), ekf.accelBias().y(), ekf.accelBias().z());
  BOOST_TEST(s.vel_rmse < 0.01);
  BOOST_TEST(s.tilt_rmse_deg < 0.2);
  // The full orientation also carries the yaw, observable only through the
  // two-foot geometry (σ_fc random walk): the unknown yaw-rate bias is learnt
  // slowly and shows up as a bounded yaw error.
  BOOST_TEST(s.ori_rmse_deg < 1.0);
  BOOST_TEST(s.always_spd);
  // Roll/pitch (base x/y) gyro-bias components are observable through gravity.
  BOOST_TEST(std::fabs(bg_base_est.x() - bg_base_true.x()) < 1e-3);
  BOOST_TEST(std::fabs(bg_base_est.y() - bg_base_true.y()) < 1e-3);
}

// (4) Walking: the swing foot is released and re-acquired at touchdown; the
// impact window is active right after each touchdown.
BOOST_AUTO_TEST_CASE(walking_releases_and_reacquires_the_swing_foot) {
  SensorNoise noise;  // no IMU biases here: this test is about contacts
  const EkfConfig cfg = testConfig(noise);
  BaseStateEkf ekf(cfg);
  Sensors sensors(noise, 3);
  sensors.measure_swing = true;
  BaseStateEkf::FootFlags prev{{true, true}};
  double touchdown_time[2] = {-1.0, -1.0};
  double worst_reacquire = 0.0, min_swing_std = 1e9, worst_impact_window_err = 0.0, max_swing_correlation = 0.0;
  int touchdowns_seen = 0, impact_checks = 0;
  double var_v_before = 0.0;
  int inflation_ok = 0, inflation_checks = 0;
  const RunStats s = run(ekf, sensors, walkTruth, 12.0, 1.0, [&](double t, const Truth& tr, const BaseStateEkf& e) {
    const auto& P = e.covariance();
    for (int i = 0; i < 2; ++i) {
      const int fi = BaseStateEkf::footIndex(i);
      if (tr.contact[i] && !prev[i]) {
        touchdown_time[i] = t;
        ++touchdowns_seen;
        BOOST_TEST(e.impactActive(i));
        ++inflation_checks;
        if (P(BaseStateEkf::kV, BaseStateEkf::kV) > var_v_before) ++inflation_ok;
      }
      // Late in the swing, the released foot's σ is large (≥ 10 cm).
      if (!tr.contact[i] && t - std::floor(t / kStep) * kStep > kStep - 2 * kDt)
        min_swing_std = std::min(min_swing_std, std::sqrt(P.block<3, 3>(fi, fi).diagonal().minCoeff()));
      // A released foot's re-anchored mean is uncorrelated with the rest of the state.
      if (!tr.contact[i]) {
        BaseStateEkf::StateCov Pc = P;
        Pc.block<3, 3>(fi, fi).setZero();
        max_swing_correlation = std::max(max_swing_correlation, Pc.middleRows<3>(fi).cwiseAbs().maxCoeff());
      }
      // 10 ms after touchdown: re-acquired, f − p matches the truth to a few mm.
      if (touchdown_time[i] > 0.0 && std::fabs(t - touchdown_time[i] - 0.010) < 0.5 * kDt) {
        // In the base frame (what leg kinematics observe; the world-frame
        // difference also carries the unobservable yaw drift).
        const double err = (e.rotation().transpose() * (e.footPosition(i) - e.position()) -
                            tr.R.transpose() * (tr.foot[i] - tr.p)).norm();
        worst_reacquire = std::max(worst_reacquire, err);
        BOOST_TEST(e.impactActive(i));
      }
      // Window closed after impact_window (20 ms).
      if (touchdown_time[i] > 0.0 && std::fabs(t - touchdown_time[i] - cfg.impact_window - 2 * kDt) < 0.5 * kDt) {
        ++impact_checks;
        worst_impact_window_err = std::max(worst_impact_window_err, e.impactTimeLeft(i));
      }
    }
    var_v_before = P(BaseStateEkf::kV, BaseStateEkf::kV);
    prev = tr.contact;
  });
  std::printf("walk: vel RMSE %.5f m/s (max %.5f), tilt RMSE %.4f deg (max %.4f), ori RMSE %.4f deg (max %.4f), "
              "height RMSE %.5f m; "
              "reacquire |err| max %.5f m, min swing sigma %.3f m, touchdowns %d, final position error %.4f m\n",
              s.vel_rmse, s.vel_max, s.tilt_rmse_deg, s.tilt_max_deg, s.ori_rmse_deg, s.ori_max_deg,
              s.pos_rel_rmse, worst_reacquire,
              min_swing_std, touchdowns_seen, s.final_position_err);
  BOOST_TEST(touchdowns_seen == 20);  // 20 steps of 0.6 s in 12 s; the last lands at t = 12 s
  BOOST_TEST(ekf.status().touchdowns == 20u);
  BOOST_TEST(ekf.status().liftoffs == 20u);
  BOOST_TEST(s.vel_rmse < 0.01);
  BOOST_TEST(s.tilt_rmse_deg < 0.2);
  BOOST_TEST(s.ori_rmse_deg < 0.5);  // includes the unobservable yaw's random walk (issue 3: < 0.5°)
  BOOST_TEST(worst_reacquire < 0.005);
  BOOST_TEST(min_swing_std > 0.1);
  BOOST_TEST(max_swing_correlation < 1e-12);
  BOOST_TEST(impact_checks == 19);  // the last window would close after the run
  BOOST_TEST(worst_impact_window_err == 0.0);
  BOOST_TEST(inflation_ok == inflation_checks);
  BOOST_TEST(s.always_spd);
}

// A foot that slips 8 cm while standing (the kinematics jump, the IMU sees
// nothing): gated out as a slip and re-anchored, the base does not follow it.
// Without the gate the update splits the jump between the base and the feet.
Truth slipTruth(double t) {
  Truth tr = standingTruth(t);
  if (t >= 2.0) tr.foot[0] += Vec3(0.08, 0.0, 0.0);
  return tr;
}
BOOST_AUTO_TEST_CASE(a_slipping_foot_is_gated_out_and_reanchored) {
  SensorNoise noise;
  BaseStateEkf ekf(testConfig(noise));
  Sensors sensors(noise, 5);
  double worst_base_err = 0.0;
  std::uint64_t slips_before = 0;
  const RunStats s = run(ekf, sensors, slipTruth, 4.0, 1.0, [&](double t, const Truth& tr, const BaseStateEkf& e) {
    if (t < 2.0 - 0.5 * kDt) slips_before = e.status().slips;
    worst_base_err = std::max(worst_base_err, (e.position() - tr.p).norm());
  });
  std::printf("slip: slips %llu (before %llu), worst base error %.4f m, foot 0 error %.4f m\n",
              static_cast<unsigned long long>(ekf.status().slips), static_cast<unsigned long long>(slips_before),
              worst_base_err, (ekf.footPosition(0) - slipTruth(4.0).foot[0]).norm());
  BOOST_TEST(slips_before == 0u);  // noise never trips the gate
  BOOST_TEST(ekf.status().slips >= 1u);
  BOOST_TEST(worst_base_err < 0.005);
  BOOST_TEST((ekf.footPosition(0) - slipTruth(4.0).foot[0]).norm() < 0.005);  // re-anchored where it is now
  BOOST_TEST(s.vel_rmse < 0.01);
  BOOST_TEST(s.always_spd);
}

// Initialization from the first sensor frame standing on both feet.
BOOST_AUTO_TEST_CASE(initialize_standing_from_gravity_and_kinematics) {
  SensorNoise noise;
  BaseStateEkf ekf(testConfig(noise));
  const double roll = 4.0 * kDeg, pitch = -6.0 * kDeg;
  Truth tr = standingTruth(0.0);
  setOrientation(tr, roll, pitch, 0.0, 0.0, 0.0, 0.0);
  ImuSample imu;
  imu.accel = tr.R.transpose() * Vec3(0, 0, kG);
  BaseStateEkf::FootMeasurements feet;
  for (int i = 0; i < 2; ++i) {
    feet[i].p_foot_base = tr.R.transpose() * (tr.foot[i] - tr.p);
    feet[i].valid = true;
  }
  BOOST_TEST(ekf.predict(imu, kDt) == EkfResult::kNotInitialized);
  BOOST_TEST(ekf.initializeStanding(imu, feet) == EkfResult::kOk);
  BOOST_TEST(ekf.status().initialized);
  BOOST_TEST(orientationErrorDeg(ekf.rotation(), tr.R) < 1e-9);
  BOOST_TEST(std::fabs(ekf.position().z() - 0.85) < 1e-12);
  BOOST_TEST(ekf.footPosition(0).z() == 0.0, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(ekf.inContact(0));
  BOOST_TEST(ekf.inContact(1));
  // Free fall (|acc| ≈ 0) is not standing: rejected.
  ImuSample falling;
  BOOST_TEST(ekf.initializeStanding(falling, feet) == EkfResult::kRejectedInput);
}

// (6) Non-finite inputs are skipped and counted; the state stays finite.
BOOST_AUTO_TEST_CASE(non_finite_inputs_are_skipped_and_counted) {
  SensorNoise noise;
  BaseStateEkf ekf(testConfig(noise));
  Sensors sensors(noise, 4);
  const TruthFn truth = standingTruth;
  const Truth tr = truth(0.0);
  ekf.reset(tr.p, tr.R, tr.v, tr.foot);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 300; ++k) {
    const double t = k * kDt;
    ImuSample imu = sensors.imu(truth, t);
    double dt = kDt;
    BaseStateEkf::FootMeasurements feet = sensors.kinematics(tr);
    BaseStateEkf::NormalForces forces{{220.0, 220.0}};
    if (k % 10 == 1) imu.gyro.y() = nan;
    if (k % 10 == 2) imu.accel.z() = inf;
    if (k % 10 == 3) dt = nan;
    if (k % 10 == 4) dt = -kDt;
    if (k % 10 == 5) feet[0].p_foot_base.x() = nan;
    if (k % 10 == 6) feet[1].cov(1, 2) = inf;
    if (k % 10 == 7) forces[0] = nan;
    const std::uint64_t predictions_before = ekf.status().predictions;
    const EkfResult r = ekf.step(imu, dt, forces, feet);
    if (k % 10 >= 1 && k % 10 <= 6) BOOST_TEST((r == EkfResult::kRejectedInput));
    // A rejected prediction is not applied (the update of the tick still runs).
    if (k % 10 >= 1 && k % 10 <= 4) BOOST_TEST(ekf.status().predictions == predictions_before);
    BOOST_REQUIRE(ekf.position().allFinite());
    BOOST_REQUIRE(ekf.velocity().allFinite());
    BOOST_REQUIRE(ekf.rotation().allFinite());
    BOOST_REQUIRE(ekf.covariance().allFinite());
    BOOST_REQUIRE(ekf.angularVelocity().allFinite());
  }
  const EkfStatus& st = ekf.status();
  BOOST_TEST(st.rejected_imu == 60u);
  BOOST_TEST(st.rejected_dt == 60u);
  BOOST_TEST(st.rejected_kinematics == 60u);
  BOOST_TEST(st.rejected_forces == 30u);
  BOOST_TEST(st.predictions == 180u);
  BOOST_TEST(st.foot_updates == 600u - 60u);
  BOOST_TEST(st.numerical_failures == 0u);
  BOOST_TEST(ekf.inContact(0));  // the NaN force held the contact
  BOOST_TEST(ekf.velocity().norm() < 0.02);
  BOOST_TEST(ekf.reset(Vec3(nan, 0, 0), Mat3::Identity(), Vec3::Zero(), tr.foot) == EkfResult::kRejectedInput);
  BOOST_TEST(ekf.position().allFinite());
}

// A covariance driven indefinite (here by an indefinite measurement
// covariance from a buggy caller) is repaired, counted and stays SPD.
BOOST_AUTO_TEST_CASE(indefinite_covariance_is_repaired) {
  SensorNoise noise;
  BaseStateEkf ekf(testConfig(noise));
  const Truth tr = standingTruth(0.0);
  ekf.reset(tr.p, tr.R, tr.v, tr.foot);
  BaseStateEkf::FootMeasurements feet;
  for (int i = 0; i < 2; ++i) {
    feet[i].p_foot_base = tr.R.transpose() * (tr.foot[i] - tr.p);
    feet[i].valid = true;
    feet[i].cov = Mat3::Identity() * 1e-6;
  }
  ImuSample imu;
  imu.accel = Vec3(0, 0, kG);
  for (int k = 0; k < 100; ++k) {
    ekf.predict(imu, kDt);
    ekf.update(feet);
  }
  feet[0].cov << 1e-8, 3e-8, 0, 3e-8, 1e-8, 0, 0, 0, 1e-8;  // eigenvalue −2e-8
  // S = HPHᵀ + Σ stays positive definite, but the Joseph update with an
  // indefinite Σ leaves P indefinite.
  BOOST_TEST(ekf.status().covariance_repairs == 0u);
  ekf.predict(imu, kDt);
  BOOST_TEST(ekf.update(feet) == EkfResult::kOk);
  BOOST_TEST(ekf.status().covariance_repairs == 1u);
  BOOST_TEST(ekf.status().numerical_failures == 0u);
  std::printf("repair: repairs %llu, numerical failures %llu\n",
              static_cast<unsigned long long>(ekf.status().covariance_repairs),
              static_cast<unsigned long long>(ekf.status().numerical_failures));
  BOOST_TEST(symmetricPositiveDefinite(ekf.covariance()));
  BOOST_TEST(ekf.position().allFinite());
}

// (7) Config validation names the field, the value and the valid range.
BOOST_AUTO_TEST_CASE(config_validation_names_the_field) {
  auto message = [](auto mutate) -> std::string {
    EkfConfig c;
    mutate(c);
    try {
      BaseStateEkf ekf(c);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  BOOST_TEST(message([](EkfConfig&) {}) == "");
  BOOST_TEST(message([](EkfConfig& c) { c.gyro_noise = -1.0; }) == "EkfConfig.gyro_noise = -1: expected > 0 (finite)");
  BOOST_TEST(message([](EkfConfig& c) { c.accel_noise = 0.0; }) == "EkfConfig.accel_noise = 0: expected > 0 (finite)");
  BOOST_TEST(message([](EkfConfig& c) { c.impact_window = 2.0; }) == "EkfConfig.impact_window = 2: expected in [0, 1] s");
  BOOST_TEST(message([](EkfConfig& c) { c.impact_foot_noise_scale = 0.5; }) ==
             "EkfConfig.impact_foot_noise_scale = 0.5: expected >= 1 (finite)");
  BOOST_TEST(message([](EkfConfig& c) { c.contact.force_off = 80.0; })
                 .find("EkfConfig.contact.force_off = 80: expected < force_on") == 0u);
  BOOST_TEST(message([](EkfConfig& c) { c.contact.dwell_ticks = 0; }) ==
             "EkfConfig.contact.dwell_ticks = 0: expected in [1, 10000]");
  BOOST_TEST(message([](EkfConfig& c) { c.R_base_imu(0, 0) = 2.0; }).find("EkfConfig.R_base_imu") == 0u);
  BOOST_TEST(message([](EkfConfig& c) { c.R_base_imu = -Mat3::Identity(); }).find("EkfConfig.R_base_imu = -1") == 0u);
  BOOST_TEST(message([](EkfConfig& c) { c.init_velocity_std = std::nan(""); })
                 .find("EkfConfig.init_velocity_std = nan") == 0u);
  BOOST_TEST(message([](EkfConfig& c) { c.dt_max = 0.0; }) == "EkfConfig.dt_max = 0: expected in (0, 1] s");
  BOOST_TEST(message([](EkfConfig& c) { c.slip_gate_nis = 0.5; }) ==
             "EkfConfig.slip_gate_nis = 0.5: expected a finite value >= 1 (a χ² threshold, 3 DOF)");
  BOOST_TEST(message([](EkfConfig& c) { c.slip_reanchor_std = 0.0; }).find("EkfConfig.slip_reanchor_std = 0") == 0u);
}

// (8) Zero heap allocation in predict / update / detectContacts / step and
// the standalone ContactDetector, over a few hundred ticks with contact
// transitions and rejected inputs.
BOOST_AUTO_TEST_CASE(per_tick_methods_do_not_allocate) {
  SensorNoise noise;
  BaseStateEkf ekf(testConfig(noise));
  Sensors sensors(noise, 5);
  const TruthFn truth = walkTruth;
  // Inputs are generated up front (std::function / RNG outside the counted region).
  constexpr int kTicks = 800;
  static ImuSample imu[kTicks];
  static BaseStateEkf::FootMeasurements feet[kTicks];
  static BaseStateEkf::NormalForces forces[kTicks];
  for (int k = 0; k < kTicks; ++k) {
    const double t = (k + 1) * kDt;
    const Truth tr = truth(t);
    imu[k] = sensors.imu(truth, t);
    feet[k] = sensors.kinematics(tr);
    for (int i = 0; i < 2; ++i) forces[k][i] = tr.contact[i] ? 220.0 : 0.0;
    if (k == 400) imu[k].gyro.x() = std::numeric_limits<double>::quiet_NaN();
    if (k == 401) feet[k][1].p_foot_base.x() = std::numeric_limits<double>::quiet_NaN();
  }
  const Truth t0 = truth(0.0);
  ekf.reset(t0.p, t0.R, t0.v, t0.foot);
  ContactDetector detector;
  const long before = poise::test::heapAllocations();
  for (int k = 0; k < kTicks; ++k) {
    if (k % 2 == 0) {
      ekf.detectContacts(forces[k]);
      ekf.predict(imu[k], kDt);
      ekf.update(feet[k]);
    } else {
      ekf.step(imu[k], kDt, forces[k], feet[k]);
    }
    detector.update(forces[k][0]);
  }
  const long after = poise::test::heapAllocations();
  BOOST_TEST(after - before == 0);
  BOOST_TEST(ekf.status().touchdowns >= 1u);
  BOOST_TEST(ekf.status().liftoffs >= 1u);
  BOOST_TEST(ekf.position().allFinite());
}
