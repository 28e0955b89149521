#include "poise/estimation/base_state_ekf.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "poise/common/config_error.hpp"
#include "poise/estimation/so3.hpp"

namespace poise {


// ---------------------------------------------------------------------------
// EkfConfig
// ---------------------------------------------------------------------------

void EkfConfig::validate() const {
  constexpr const char* kOwner = "EkfConfig";
  checkRanges(kOwner, *this);
  if (!R_base_imu.allFinite()) throwConfigError(kOwner, "R_base_imu", std::nan(""), "a finite rotation matrix");
  const double ortho = (R_base_imu.transpose() * R_base_imu - Mat3::Identity()).cwiseAbs().maxCoeff();
  if (ortho > 1e-6) throwConfigError(kOwner, "R_base_imu", ortho, "orthonormal (max |RᵀR − I| ≤ 1e-6)");
  const double det = R_base_imu.determinant();
  if (det < 0.0) throwConfigError(kOwner, "R_base_imu", det, "det = +1 (a rotation, not a reflection)");
  if (!p_imu_base.allFinite() || p_imu_base.norm() > 2.0)
    throwConfigError(kOwner, "p_imu_base", p_imu_base.norm(), "finite with |p| <= 2 m");
  contact.validate("EkfConfig.contact");
}

const char* to_string(EkfResult r) {
  switch (r) {
    case EkfResult::kOk: return "ok";
    case EkfResult::kNotInitialized: return "not_initialized";
    case EkfResult::kRejectedInput: return "rejected_input";
    case EkfResult::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------
// BaseStateEkf
// ---------------------------------------------------------------------------

BaseStateEkf::BaseStateEkf(const EkfConfig& config)
    : config_((config.validate(), config)),
      g_world_(0.0, 0.0, -config.gravity),
      detector_{{ContactDetector(config.contact), ContactDetector(config.contact)}} {
  P_ = initialCovariance();
}

BaseStateEkf::StateCov BaseStateEkf::initialCovariance() const {
  StateCov P = StateCov::Zero();
  auto block = [&P](int at, double std) { P.block<3, 3>(at, at).diagonal().setConstant(std * std); };
  block(kP, config_.init_position_std);
  block(kV, config_.init_velocity_std);
  // Roll/pitch and yaw priors about the world axes, mapped to the local
  // rotation error (δθ_world = R δθ): Σ_θ = Rᵀ diag(σ_rp², σ_rp², σ_yaw²) R.
  const Vec3 var_world(config_.init_orientation_std * config_.init_orientation_std,
                       config_.init_orientation_std * config_.init_orientation_std,
                       config_.init_yaw_std * config_.init_yaw_std);
  P.block<3, 3>(kTheta, kTheta) = R_.transpose() * var_world.asDiagonal() * R_;
  for (int i = 0; i < kNumFeet; ++i) block(footIndex(i), config_.init_foot_std);
  block(kBg, config_.init_gyro_bias_std);
  block(kBa, config_.init_accel_bias_std);
  return P;
}

EkfResult BaseStateEkf::reset(const Vec3& p_base_world, const Mat3& R_world_base, const Vec3& v_base_world,
                              const Feet& p_foot_world, const Vec3& gyro_bias, const Vec3& accel_bias,
                              const FootFlags& in_contact) {
  bool ok = p_base_world.allFinite() && R_world_base.allFinite() && v_base_world.allFinite() &&
            gyro_bias.allFinite() && accel_bias.allFinite();
  for (const Vec3& f : p_foot_world) ok = ok && f.allFinite();
  if (!ok) return EkfResult::kRejectedInput;
  p_ = p_base_world;
  v_ = v_base_world;
  R_ = so3::normalize(R_world_base);
  f_ = p_foot_world;
  b_g_ = gyro_bias;
  b_a_ = accel_bias;
  P_ = initialCovariance();
  last_gyro_ = b_g_;  // ω = 0 until the first sample
  for (int i = 0; i < kNumFeet; ++i) {
    contact_[i] = in_contact[i];
    impact_left_[i] = 0.0;
    detector_[i].reset(in_contact[i]);
  }
  status_.initialized = true;
  return EkfResult::kOk;
}

EkfResult BaseStateEkf::initializeStanding(const ImuSample& imu, const FootMeasurements& feet,
                                           double ground_height, const Vec2& x_y_base) {
  if (!imu.accel.allFinite() || !imu.gyro.allFinite() || !std::isfinite(ground_height) || !x_y_base.allFinite())
    return EkfResult::kRejectedInput;
  for (const FootKinematics& m : feet)
    if (!m.valid || !m.p_foot_base.allFinite()) return EkfResult::kRejectedInput;
  // Standing still: the specific force is −g seen from the IMU, i.e. "up".
  const Vec3 up_base = config_.R_base_imu * imu.accel;
  const double n = up_base.norm();
  if (!(std::fabs(n - config_.gravity) < 0.2 * config_.gravity)) return EkfResult::kRejectedInput;
  const Vec3 u = up_base / n;  // world z axis expressed in the base frame = third row of R
  // Yaw 0: R = Ry(pitch) Rx(roll) (ZYX with ψ = 0); Rᵀ e_z = (−sθ, cθ sφ, cθ cφ).
  const double roll = std::atan2(u.y(), u.z());
  const double pitch = std::atan2(-u.x(), std::sqrt(u.y() * u.y() + u.z() * u.z()));
  const Mat3 R = (Eigen::AngleAxisd(pitch, Vec3::UnitY()) * Eigen::AngleAxisd(roll, Vec3::UnitX())).toRotationMatrix();
  double lowest = 0.0;
  for (int i = 0; i < kNumFeet; ++i) {
    const double z = (R * feet[i].p_foot_base).z();
    lowest = (i == 0) ? z : std::min(lowest, z);
  }
  const Vec3 p(x_y_base.x(), x_y_base.y(), ground_height - lowest);
  Feet f;
  for (int i = 0; i < kNumFeet; ++i) f[i] = p + R * feet[i].p_foot_base;
  const EkfResult r = reset(p, R, Vec3::Zero(), f, Vec3::Zero(), Vec3::Zero(), {true, true});
  last_gyro_ = imu.gyro;
  return r;
}

void BaseStateEkf::setContacts(const FootFlags& in_contact) {
  for (int i = 0; i < kNumFeet; ++i) {
    if (in_contact[i] && !contact_[i]) {
      ++status_.touchdowns;
      impact_left_[i] = config_.impact_window;
    } else if (!in_contact[i] && contact_[i]) {
      ++status_.liftoffs;
      impact_left_[i] = 0.0;
    }
    contact_[i] = in_contact[i];
  }
}

void BaseStateEkf::detectContacts(const NormalForces& normal_force) {
  FootFlags flags;
  for (int i = 0; i < kNumFeet; ++i) {
    if (!std::isfinite(normal_force[i])) ++status_.rejected_forces;
    detector_[i].update(normal_force[i]);
    flags[i] = detector_[i].inContact();
  }
  setContacts(flags);
}

EkfResult BaseStateEkf::predict(const ImuSample& imu, double dt) {
  const EkfResult r = propagate(imu, dt);
  if (r == EkfResult::kOk) conditionCovariance();
  return r;
}

EkfResult BaseStateEkf::propagate(const ImuSample& imu, double dt) {
  if (!status_.initialized) return EkfResult::kNotInitialized;
  if (!(std::isfinite(dt) && dt > 0.0 && dt <= config_.dt_max)) {
    ++status_.rejected_dt;
    return EkfResult::kRejectedInput;
  }
  if (!imu.gyro.allFinite() || !imu.accel.allFinite()) {
    ++status_.rejected_imu;
    return EkfResult::kRejectedInput;
  }

  const Mat3& Rbi = config_.R_base_imu;
  const Vec3 w = Rbi * (imu.gyro - b_g_);     // base angular rate, base frame
  const Vec3 f_b = Rbi * (imu.accel - b_a_);  // specific force, base axes
  const Vec3& r = config_.p_imu_base;
  const Vec3 a = R_ * (f_b - w.cross(w.cross(r))) + g_world_;  // base acceleration, world
  const Vec3 phi = w * dt;
  const Mat3 dR = so3::exp(phi);

  const Vec3 p_new = p_ + v_ * dt + 0.5 * dt * dt * a;
  const Vec3 v_new = v_ + a * dt;
  const Mat3 R_new = R_ * dR;
  if (!p_new.allFinite() || !v_new.allFinite() || !R_new.allFinite()) {
    ++status_.numerical_failures;
    return EkfResult::kNumericalFailure;
  }

  // Error-state transition F = I + N; N's non-zero blocks (rows p, v, θ):
  const Mat3 RSf = R_ * so3::skew(f_b);
  const Mat3 RRbi = R_ * Rbi;
  N_.block<3, 3>(kP, kV).diagonal().setConstant(dt);
  N_.block<3, 3>(kP, kTheta) = (-0.5 * dt * dt) * RSf;
  N_.block<3, 3>(kP, kBa) = (-0.5 * dt * dt) * RRbi;
  N_.block<3, 3>(kV, kTheta) = -dt * RSf;
  N_.block<3, 3>(kV, kBa) = -dt * RRbi;
  N_.block<3, 3>(kTheta, kTheta) = dR.transpose() - Mat3::Identity();
  N_.block<3, 3>(kTheta, kBg) = -dt * so3::rightJacobian(phi) * Rbi;

  // F P Fᵀ = P + N P + (N P)ᵀ + N P Nᵀ (P symmetric): 9×21 products instead of
  // two dense 21³ ones, and over N's seven non-zero 3×3 blocks only.
  const auto Nb = [this](int r, int c) { return N_.block<3, 3>(r, c); };
  G_.middleRows<3>(kP).noalias() = dt * P_.middleRows<3>(kV);
  G_.middleRows<3>(kP).noalias() += Nb(kP, kTheta) * P_.middleRows<3>(kTheta);
  G_.middleRows<3>(kP).noalias() += Nb(kP, kBa) * P_.middleRows<3>(kBa);
  G_.middleRows<3>(kV).noalias() = Nb(kV, kTheta) * P_.middleRows<3>(kTheta);
  G_.middleRows<3>(kV).noalias() += Nb(kV, kBa) * P_.middleRows<3>(kBa);
  G_.middleRows<3>(kTheta).noalias() = Nb(kTheta, kTheta) * P_.middleRows<3>(kTheta);
  G_.middleRows<3>(kTheta).noalias() += Nb(kTheta, kBg) * P_.middleRows<3>(kBg);
  Eigen::Matrix<double, kMovingRows, kMovingRows> GNt;  // G Nᵀ, by column blocks of N's rows
  GNt.middleCols<3>(kP).noalias() = dt * G_.middleCols<3>(kV);
  GNt.middleCols<3>(kP).noalias() += G_.middleCols<3>(kTheta) * Nb(kP, kTheta).transpose();
  GNt.middleCols<3>(kP).noalias() += G_.middleCols<3>(kBa) * Nb(kP, kBa).transpose();
  GNt.middleCols<3>(kV).noalias() = G_.middleCols<3>(kTheta) * Nb(kV, kTheta).transpose();
  GNt.middleCols<3>(kV).noalias() += G_.middleCols<3>(kBa) * Nb(kV, kBa).transpose();
  GNt.middleCols<3>(kTheta).noalias() = G_.middleCols<3>(kTheta) * Nb(kTheta, kTheta).transpose();
  GNt.middleCols<3>(kTheta).noalias() += G_.middleCols<3>(kBg) * Nb(kTheta, kBg).transpose();
  P_.topRows<kMovingRows>() += G_;
  P_.leftCols<kMovingRows>() += G_.transpose();
  P_.topLeftCorner<kMovingRows, kMovingRows>() += GNt;

  // Process noise (diagonal: all densities isotropic).
  bool any_impact = false;
  for (int i = 0; i < kNumFeet; ++i) any_impact = any_impact || impact_left_[i] > 0.0;
  const double sv = config_.accel_noise * (any_impact ? config_.impact_accel_noise_scale : 1.0);
  auto addNoise = [this, dt](int at, double density) {
    P_.block<3, 3>(at, at).diagonal().array() += density * density * dt;
  };
  addNoise(kV, sv);
  addNoise(kTheta, config_.gyro_noise);
  addNoise(kBg, config_.gyro_bias_walk);
  addNoise(kBa, config_.accel_bias_walk);
  const double swing_cap = config_.foot_swing_max_std * config_.foot_swing_max_std;
  for (int i = 0; i < kNumFeet; ++i) {
    const int at = footIndex(i);
    if (contact_[i]) {
      const double s = config_.foot_contact_noise * (impact_left_[i] > 0.0 ? config_.impact_foot_noise_scale : 1.0);
      addNoise(at, s);
    } else {
      // Released foot: grow its variance up to the cap (per axis).
      const double q = config_.foot_swing_noise * config_.foot_swing_noise * dt;
      for (int k = 0; k < 3; ++k) {
        double& d = P_(at + k, at + k);
        if (d < swing_cap) d = std::min(d + q, swing_cap);
      }
    }
    impact_left_[i] = std::max(0.0, impact_left_[i] - dt);
  }

  p_ = p_new;
  v_ = v_new;
  R_ = R_new;
  last_gyro_ = imu.gyro;
  ++status_.predictions;
  return EkfResult::kOk;
}

void BaseStateEkf::reanchorFoot(int i, const FootKinematics& m, const Vec3& variance) {
  const Vec3 f_new = p_ + R_ * m.p_foot_base;
  if (!f_new.allFinite()) return;
  f_[i] = f_new;
  // The re-anchored mean carries no memory of where the foot was: drop its
  // correlations too (kept, they tie a mean that no longer exists to the base
  // and the other foot, and the next updates drag the base along with it).
  const int fi = footIndex(i);
  P_.middleRows<3>(fi).setZero();
  P_.middleCols<3>(fi).setZero();
  P_.block<3, 3>(fi, fi).diagonal() = variance;
}

bool BaseStateEkf::updateFoot(int i, const FootKinematics& m, EkfResult& result) {
  auto worse = [&result](EkfResult r) {
    if (static_cast<int>(r) > static_cast<int>(result)) result = r;
  };
  if (!m.p_foot_base.allFinite() || !m.cov.allFinite()) {
    ++status_.rejected_kinematics;
    worse(EkfResult::kRejectedInput);
    return false;
  }
  const int fi = footIndex(i);
  if (!contact_[i]) {
    // Released foot: follow the kinematics (the mean; its correlations dropped, see the header).
    reanchorFoot(i, m, P_.block<3, 3>(fi, fi).diagonal());
    return false;
  }

  const Mat3 Rt = R_.transpose();
  const Vec3 s_hat = Rt * (f_[i] - p_);
  const Vec3 innovation = m.p_foot_base - s_hat;

  // H = ∂(innovation)/∂(error state) is zero but for three 3 × 3 blocks:
  // −Rᵀ (position), [ŝ]× (attitude), Rᵀ (foot i). P Hᵀ and H P Hᵀ from those
  // blocks only: 21×3×3 products instead of 21×21×3 with the zeros.
  const Mat3 S_hat = so3::skew(s_hat);
  Eigen::Matrix<double, kDim, 3> PHt;
  PHt.noalias() = (P_.middleCols<3>(fi) - P_.middleCols<3>(kP)) * R_;
  PHt.noalias() += P_.middleCols<3>(kTheta) * S_hat.transpose();

  const double floor2 = config_.kinematics_noise_floor * config_.kinematics_noise_floor;
  Mat3 Rm = 0.5 * (m.cov + m.cov.transpose());
  Rm.diagonal().array() += floor2;

  Mat3 S = Rt * (PHt.middleRows<3>(fi) - PHt.middleRows<3>(kP));
  S.noalias() += S_hat * PHt.middleRows<3>(kTheta);
  S += Rm;
  S = 0.5 * (S + S.transpose());
  const Eigen::LLT<Mat3> llt(S);
  if (llt.info() != Eigen::Success) {
    ++status_.numerical_failures;
    worse(EkfResult::kNumericalFailure);
    return false;
  }
  // Slip gate: an innovation far beyond S is a slip (or bad kinematics), not information.
  const double nis = innovation.dot(llt.solve(innovation));
  if (!(nis <= config_.slip_gate_nis)) {
    ++status_.slips;
    const double v = config_.slip_reanchor_std * config_.slip_reanchor_std;
    reanchorFoot(i, m, Vec3::Constant(v));
    return false;
  }
  // K = P Hᵀ S⁻¹  ⇔  Kᵀ = S⁻¹ (P Hᵀ)ᵀ  (S symmetric).
  const Eigen::Matrix<double, kDim, 3> K = llt.solve(PHt.transpose()).transpose();
  const Eigen::Matrix<double, kDim, 1> dx = K * innovation;
  if (!K.allFinite() || !dx.allFinite()) {
    ++status_.numerical_failures;
    worse(EkfResult::kNumericalFailure);
    return false;
  }

  // With the optimal gain the Joseph form equals P − K S Kᵀ = P − K (P Hᵀ)ᵀ:
  // a rank-3 update (21·21·3 products) instead of two dense 21³ products per
  // foot. Symmetry and definiteness are restored by conditionCovariance().
  P_.noalias() -= K * PHt.transpose();

  // Error injection.
  p_ += dx.segment<3>(kP);
  v_ += dx.segment<3>(kV);
  R_ = R_ * so3::exp(dx.segment<3>(kTheta));
  for (int k = 0; k < kNumFeet; ++k) f_[k] += dx.segment<3>(footIndex(k));
  b_g_ += dx.segment<3>(kBg);
  b_a_ += dx.segment<3>(kBa);
  ++status_.foot_updates;
  return true;
}

EkfResult BaseStateEkf::update(const FootMeasurements& feet) {
  bool corrected = false;
  const EkfResult r = correct(feet, corrected);
  if (corrected) conditionCovariance();
  return r;
}

EkfResult BaseStateEkf::correct(const FootMeasurements& feet, bool& corrected) {
  corrected = false;
  if (!status_.initialized) return EkfResult::kNotInitialized;
  EkfResult result = EkfResult::kOk;
  for (int i = 0; i < kNumFeet; ++i) {
    if (!feet[i].valid) continue;
    corrected = updateFoot(i, feet[i], result) || corrected;
  }
  if (corrected) R_ = so3::normalize(R_);
  return result;
}

EkfResult BaseStateEkf::step(const ImuSample& imu, double dt, const NormalForces& normal_force,
                             const FootMeasurements& feet) {
  detectContacts(normal_force);
  const EkfResult rp = propagate(imu, dt);
  bool corrected = false;
  const EkfResult ru = correct(feet, corrected);
  // One symmetrization + definiteness check per tick, after both stages.
  if (rp == EkfResult::kOk || corrected) conditionCovariance();
  return static_cast<int>(rp) >= static_cast<int>(ru) ? rp : ru;
}

void BaseStateEkf::conditionCovariance() {
  if (!P_.allFinite()) {
    P_ = initialCovariance();
    ++status_.covariance_resets;
    return;
  }
  tmp_ = 0.5 * (P_ + P_.transpose());
  P_ = tmp_;
  llt_.compute(P_);
  if (llt_.info() == Eigen::Success) return;
  ++status_.covariance_repairs;
  const double floor = config_.covariance_floor;
  for (int k = 0; k < kDim; ++k) P_(k, k) = std::max(std::fabs(P_(k, k)), floor);
  llt_.compute(P_);
  if (llt_.info() == Eigen::Success) return;
  // Still indefinite: keep the (floored) variances, drop the correlations.
  const Eigen::Matrix<double, kDim, 1> d = P_.diagonal();
  P_ = d.asDiagonal();
}

}  // namespace poise
