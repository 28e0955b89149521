// BaseStateEkf — floating-base state estimator (Parallel Ankle Kinematics and Momentum Coordination §4.3): an error-state
// EKF fusing the IMU with the leg kinematics of the feet in contact, after
// Bloesch et al. 2012, "State estimation for legged robots: consistent fusion
// of leg kinematics and IMU" (the filter of MIT Cheetah / legged_control).
// It uses only what a real robot has — IMU gyro + accelerometer, joint
// encoders (through the caller's leg / parallel-ankle kinematics), foot F/T —
// never a simulator's ground truth.
//
// ── State (nominal) ─────────────────────────────────────────────────────────
//   p   = p_base_world        [m]     base (pelvis origin) position, world
//   v   = v_base_world        [m/s]   base velocity, world
//   R   = R_world_base                base orientation
//   f_i = p_foot_world[i]     [m]     foot i (0 = left, 1 = right) contact point
//   b_g                       [rad/s] gyro bias, IMU frame
//   b_a                       [m/s²]  accelerometer bias, IMU frame
// Error state δx (21, this order): [δp, δv, δθ, δf_0, δf_1, δb_g, δb_a] with
// the rotation error on the right (local / base frame): R = R̂ Exp(δθ); every
// other error is additive (x = x̂ + δx). P = Cov(δx), 21 × 21, fixed size.
//
// ── Prediction (IMU, every tick) ────────────────────────────────────────────
// IMU frame: R_base_imu (rotation), p_imu_base (IMU origin in the base frame).
//   ω   = R_base_imu (gyro − b_g)                   base angular rate, base frame
//   f_b = R_base_imu (acc − b_a)                    specific force, base axes
//   a   = R f_b + g − R (ω × (ω × p_imu_base))      base acceleration, world
//         (g = (0, 0, −9.81); the accelerometer measures a_imu − g. The lever
//          arm's centripetal term is removed; its ω̇ × r term is neglected —
//          differentiating a noisy gyro is worse than the term for a pelvis IMU
//          a few cm from the base origin. Default offset 0.)
//   p ← p + v dt + ½ a dt²,   v ← v + a dt,   R ← R Exp(ω dt),
//   f_i ← f_i (random walk),  b ← b (random walk).
// Error dynamics, discretized to first order (F = ∂δx⁺/∂δx):
//   δp⁺ = δp + dt δv − ½dt² R[f_b]× δθ − ½dt² R R_bi δb_a
//   δv⁺ = δv − dt R[f_b]× δθ − dt R R_bi δb_a + w_v
//   δθ⁺ = Exp(ω dt)ᵀ δθ − dt Jr(ω dt) R_bi δb_g + w_θ
//   δf_i⁺ = δf_i + w_fi,   δb⁺ = δb + w_b
// Process noise (all isotropic, continuous densities × dt):
//   Q_v = (σ_a s_v)² dt,  Q_θ = σ_g² dt,  Q_b = σ_bw² dt,
//   Q_fi = σ_fc² dt (in contact; × impact_foot_noise_scale² during the impact
//          window) or σ_fs² dt (not in contact: the swing foot is released; its
//          variance stops growing at foot_swing_max_std²),
//   s_v = impact_accel_noise_scale during any foot's impact window, else 1.
// Impact adaptation (Parallel Ankle Kinematics and Momentum Coordination: "adapt the process noise covariance when a foot
// impact is detected"): a touchdown (contact false → true) opens a window of
// impact_window seconds in which that foot's position noise and the velocity
// noise are inflated — the foot may still slide/settle and the IMU sees the
// impact spike.
//
// ── Update (leg kinematics, each foot in contact, every tick) ──────────────
//   z_i = s_i = R_world_baseᵀ (f_i − p)  foot position relative to the base in
//   the BASE frame, computed by the caller from the encoders (parallel-ankle FK
//   for the ankle angles), with its 3 × 3 covariance Σ_i (the caller maps the
//   encoder noise through the leg Jacobian). The estimator adds
//   kinematics_noise_floor² I to Σ_i.
//   H_i = [−Rᵀ, 0, [ŝ_i]×, (Rᵀ at f_i), 0, 0]   (ŝ_i = R̂ᵀ(f̂_i − p̂))
// Feet are processed one after the other (3 × 3 innovation, fixed-size LLT),
// covariance update P ← P − K S Kᵀ (= Joseph form at the optimal gain; symmetry
// and definiteness restored after the updates). A foot not in contact whose measurement is
// valid has its MEAN re-anchored to the kinematics, f_i = p + R s_i (its
// variance is huge, so this is the uninformative-prior limit of an update and
// gives a sensible estimate at touchdown); its correlations with the rest of
// the state are dropped (its variance is kept).
// Slip gate: a foot in contact whose NIS = νᵀ S⁻¹ ν exceeds slip_gate_nis is
// not used; its contact point is re-anchored the same way, with variance
// slip_reanchor_std², and counted (EkfStatus::slips).
//
// ── Observability (what to expect) ─────────────────────────────────────────
// Observable: velocity, roll/pitch (gravity), foot positions relative to the
// base, the gyro bias about the horizontal axes. Not observable: the absolute
// position and yaw (a gauge fixed by reset(), drifting slowly) and, without
// enough rotation, a horizontal accelerometer bias, which looks like a tilt of
// b_a/g (0.01 m/s² ≈ 0.06°). The yaw-rate bias is seen only through the
// two-foot geometry in double support.
//
// ── Robustness ──────────────────────────────────────────────────────────────
// Non-finite input (IMU, dt, a foot measurement or its covariance, a force) →
// that prediction / update is skipped and counted; the state is never written
// with a non-finite value. After each step P is symmetrized and checked by a
// fixed-size Cholesky; a P that is not positive definite is repaired (diagonal
// floored at covariance_floor, then off-diagonals dropped if still needed) and
// counted; a non-finite P is reset to the initial covariance and counted.
//
// Lifecycle: construct with an EkfConfig (validated, throws) → reset(...) or
// initializeStanding(...) → every tick: detectContacts / setContacts,
// predict, update (or step). All per-tick methods are RT-safe: no heap
// allocation, no exception.
#pragma once

#include <Eigen/Cholesky>
#include <array>
#include <cstdint>

#include "poise/common/robot_io.hpp"  // ImuSample (IMU frame: gyro [rad/s], specific force [m/s²])
#include "poise/common/types.hpp"
#include "poise/estimation/contact_detector.hpp"

namespace poise {

/// Everything the filter needs, fixed at configure time. Noise densities are
/// continuous-time (the per-tick variance is density² × dt).
///
/// IMU defaults: an industrial MEMS IMU (ADIS1647x / BMI088 class) sampled at
/// 1 kHz. Datasheet white noise is ~1.5e-4 rad/s/√Hz (gyro) and ~1e-3 m/s²/√Hz
/// (accel); the defaults are inflated (×7, ×10) to cover vibration, impacts,
/// scale-factor and lever-arm errors on a walking robot: at 1 kHz they are a
/// per-sample σ of 0.032 rad/s and 0.32 m/s².
struct EkfConfig {
  // --- IMU ---
  double gyro_noise{1e-3};             ///< σ_g   [rad/s/√Hz]
  double accel_noise{1e-2};            ///< σ_a   [m/s²/√Hz]
  double gyro_bias_walk{1e-5};         ///< σ_bgw [rad/s²/√Hz] (in-run bias instability ~ 10°/h)
  double accel_bias_walk{1e-4};        ///< σ_baw [m/s³/√Hz]
  double gravity{9.81};                ///< |g| [m/s²], g_world = (0, 0, −gravity)
  Mat3 R_base_imu{Mat3::Identity()};   ///< IMU axes in the base frame (orthonormal)
  Vec3 p_imu_base{Vec3::Zero()};       ///< IMU origin in the base frame [m]

  // --- feet ---
  double foot_contact_noise{5e-4};     ///< σ_fc [m/√s] random walk of a foot in contact (rolling, slip)
  double foot_swing_noise{1.0};        ///< σ_fs [m/√s] random walk of a foot not in contact
  double foot_swing_max_std{1.0};      ///< cap on a released foot's position σ [m]
  double kinematics_noise_floor{1e-3}; ///< σ added to every kinematics measurement [m]

  // --- impact adaptation (Parallel Ankle Kinematics and Momentum Coordination §4.3) ---
  double impact_window{0.02};          ///< duration of the inflated noise after touchdown [s]
  double impact_foot_noise_scale{10.0};   ///< × σ_fc for the landing foot during the window (≥ 1)
  double impact_accel_noise_scale{5.0};   ///< × σ_a during any foot's window (≥ 1)

  // --- contact detection (F/T normal force) ---
  ContactDetectorConfig contact{};

  // --- initial covariance (standard deviations) and numerical safety ---
  // The absolute position and the yaw are a gauge (no IMU + leg-kinematics
  // filter observes them): reset() defines them, so their priors are small;
  // a large yaw prior would let noise rotate base and feet together.
  double init_position_std{1e-3};      ///< [m]
  double init_velocity_std{0.1};       ///< [m/s]
  double init_orientation_std{0.05};   ///< roll / pitch about the world x, y axes [rad]
  double init_yaw_std{1e-3};           ///< yaw about the world z axis [rad]
  double init_foot_std{0.01};          ///< [m]
  double init_gyro_bias_std{0.01};     ///< [rad/s]
  double init_accel_bias_std{0.05};     ///< [m/s²]
  double covariance_floor{1e-14};      ///< diagonal floor used when P is repaired [unit²]

  // --- prediction step sanity ---
  double dt_max{0.05};                 ///< a predict with dt ∉ (0, dt_max] is skipped [s]

  // --- slip / outlier gate on the leg kinematics ---
  /// A foot in contact whose innovation's Mahalanobis distance² (NIS, χ² with
  /// 3 DOF) exceeds this is taken to have slipped (or its kinematics to be
  /// wrong): no update from it this tick; its contact point is re-anchored to
  /// the kinematics (mean and an independent σ = slip_reanchor_std). 100 ≈ a
  /// 10σ innovation: never reached by noise; one bad update of that size drags
  /// the base along (a foot slipping in a fall can move the estimate by decimetres).
  double slip_gate_nis{100.0};
  double slip_reanchor_std{0.01};      ///< σ of a re-anchored contact point [m]

  template <class V>
  static void fields(V& v) {
    using C = EkfConfig;
    const auto pos = field::positive("> 0 (finite)");
    const auto one = field::atLeast(1.0, ">= 1 (finite)");
    v("gyro_noise", &C::gyro_noise, pos, "rad/s/√Hz", "σ_g, gyro white noise");
    v("accel_noise", &C::accel_noise, pos, "m/s²/√Hz", "σ_a, accelerometer white noise");
    v("gyro_bias_walk", &C::gyro_bias_walk, pos, "rad/s²/√Hz", "σ_bgw, gyro bias random walk");
    v("accel_bias_walk", &C::accel_bias_walk, pos, "m/s³/√Hz", "σ_baw, accelerometer bias random walk");
    v("gravity", &C::gravity, field::inOpen(0.0, 100.0, "in (0, 100) m/s²"), "m/s²", "|g|, g_world = (0, 0, −gravity)");
    v("R_base_imu", &C::R_base_imu, field::any(), "", "IMU axes in the base frame (a rotation)");
    v("p_imu_base", &C::p_imu_base, field::any(), "m", "IMU origin in the base frame (|p| ≤ 2 m)");
    v("foot_contact_noise", &C::foot_contact_noise, pos, "m/√s", "σ_fc, random walk of a foot in contact");
    v("foot_swing_noise", &C::foot_swing_noise, pos, "m/√s", "σ_fs, random walk of a foot not in contact");
    v("foot_swing_max_std", &C::foot_swing_max_std, pos, "m", "cap on a released foot's position σ");
    v("kinematics_noise_floor", &C::kinematics_noise_floor, pos, "m", "σ added to every kinematics measurement");
    v("impact_window", &C::impact_window, field::in(0.0, 1.0, "in [0, 1] s"), "s", "inflated noise after a touchdown for this long");
    v("impact_foot_noise_scale", &C::impact_foot_noise_scale, one, "", "× σ_fc for the landing foot during the window");
    v("impact_accel_noise_scale", &C::impact_accel_noise_scale, one, "", "× σ_a during any foot's window");
    v("contact", &C::contact, field::any(), "", "contact detection on the F/T normal force (ContactDetectorConfig)");
    v("init_position_std", &C::init_position_std, pos, "m", "initial σ of the base position");
    v("init_velocity_std", &C::init_velocity_std, pos, "m/s", "initial σ of the base velocity");
    v("init_orientation_std", &C::init_orientation_std, pos, "rad", "initial σ of roll / pitch");
    v("init_yaw_std", &C::init_yaw_std, pos, "rad", "initial σ of yaw");
    v("init_foot_std", &C::init_foot_std, pos, "m", "initial σ of the foot positions");
    v("init_gyro_bias_std", &C::init_gyro_bias_std, pos, "rad/s", "initial σ of the gyro bias");
    v("init_accel_bias_std", &C::init_accel_bias_std, pos, "m/s²", "initial σ of the accelerometer bias");
    v("covariance_floor", &C::covariance_floor, field::inOpen(0.0, 1e-3, "in (0, 1e-3)"), "unit²", "diagonal floor when P is repaired");
    v("dt_max", &C::dt_max, field::inOpenLow(0.0, 1.0, "in (0, 1] s"), "s", "a predict with dt ∉ (0, dt_max] is skipped");
    v("slip_gate_nis", &C::slip_gate_nis, field::atLeast(1.0, "a finite value >= 1 (a χ² threshold, 3 DOF)"), "",
      "a foot whose innovation NIS (χ², 3 DOF) exceeds this slipped: re-anchored, no update");
    v("slip_reanchor_std", &C::slip_reanchor_std, pos, "m", "σ of a re-anchored contact point");
  }

  /// Throws std::invalid_argument "EkfConfig.<field> = <value>: expected <range>"
  /// for the first invalid field. Not RT-safe (configure time).
  void validate() const;
};

/// Leg kinematics of one foot, from the encoders (caller-computed).
struct FootKinematics {
  Vec3 p_foot_base{Vec3::Zero()};          ///< s_i: foot contact point relative to the base, base frame [m]
  Mat3 cov{Mat3::Identity() * 1e-6};       ///< Cov(s_i) [m²] (the floor is added on top)
  bool valid{false};                        ///< false: no measurement this tick (skip)
};

/// Result of a per-tick call.
enum class EkfResult : std::uint8_t {
  kOk = 0,
  kNotInitialized,    ///< reset()/initializeStanding() has not been called
  kRejectedInput,     ///< non-finite input or dt out of range: skipped, state kept
  kNumericalFailure,  ///< the step produced a non-finite state or an indefinite S: skipped
};

const char* to_string(EkfResult r);

/// Counters since construction (or the last reset, see reset()).
struct EkfStatus {
  std::uint64_t predictions{0};            ///< predict steps applied
  std::uint64_t foot_updates{0};           ///< per-foot kinematics updates applied
  std::uint64_t rejected_imu{0};           ///< predicts skipped: non-finite IMU sample
  std::uint64_t rejected_dt{0};            ///< predicts skipped: dt non-finite or ∉ (0, dt_max]
  std::uint64_t rejected_kinematics{0};    ///< foot updates skipped: non-finite s_i or Σ_i
  std::uint64_t rejected_forces{0};        ///< non-finite normal-force samples (detectContacts)
  std::uint64_t numerical_failures{0};     ///< steps discarded: non-finite result / indefinite S
  std::uint64_t covariance_repairs{0};     ///< P not positive definite → repaired
  std::uint64_t covariance_resets{0};      ///< P non-finite → reset to the initial covariance
  std::uint64_t touchdowns{0};
  std::uint64_t liftoffs{0};
  std::uint64_t slips{0};                  ///< foot updates gated out (NIS > slip_gate_nis) and re-anchored
  bool initialized{false};
};

class BaseStateEkf {
 public:
  static constexpr int kNumFeet = 2;
  static constexpr int kDim = 21;
  // Error-state block offsets.
  static constexpr int kP = 0, kV = 3, kTheta = 6, kFoot0 = 9, kBg = 15, kBa = 18;
  static constexpr int footIndex(int i) { return kFoot0 + 3 * i; }

  using StateCov = Eigen::Matrix<double, kDim, kDim>;
  using Feet = std::array<Vec3, kNumFeet>;
  using FootFlags = std::array<bool, kNumFeet>;
  using FootMeasurements = std::array<FootKinematics, kNumFeet>;
  using NormalForces = std::array<double, kNumFeet>;

  /// Validates the config (throws std::invalid_argument naming the field).
  explicit BaseStateEkf(const EkfConfig& config = EkfConfig{});

  const EkfConfig& config() const { return config_; }

  // --- initialization (RT-safe; both set initialized) ---

  /// Sets the state and the initial covariance (from the init_*_std fields);
  /// contacts are set to `in_contact` without touchdown events, counters kept.
  /// Returns kRejectedInput (state untouched) if any input is non-finite.
  EkfResult reset(const Vec3& p_base_world, const Mat3& R_world_base, const Vec3& v_base_world,
                  const Feet& p_foot_world, const Vec3& gyro_bias = Vec3::Zero(),
                  const Vec3& accel_bias = Vec3::Zero(), const FootFlags& in_contact = {true, true});

  /// Initialization from the first sensor frame, standing still on both feet:
  /// roll and pitch from the accelerometer's gravity direction (yaw = 0),
  /// v = 0, biases 0, both feet in contact; the base is placed at
  /// (x_y_base.x, x_y_base.y, ground_height + height) where height is such
  /// that the lower foot is on the ground, f_i = p + R s_i.
  /// kRejectedInput if a value is non-finite, a foot is invalid or |acc| is
  /// not within 20 % of gravity (not standing still).
  EkfResult initializeStanding(const ImuSample& imu, const FootMeasurements& feet,
                               double ground_height = 0.0, const Vec2& x_y_base = Vec2::Zero());

  // --- per tick (RT-safe) ---

  /// Contact flags for this tick; a false → true transition is a touchdown
  /// (opens the impact window), true → false a liftoff.
  void setContacts(const FootFlags& in_contact);

  /// Runs the two internal ContactDetectors (config.contact) on the F/T normal
  /// forces [N] and applies the result with setContacts. Non-finite forces
  /// hold that foot's state (counted in rejected_forces).
  void detectContacts(const NormalForces& normal_force);

  /// IMU prediction over dt [s].
  EkfResult predict(const ImuSample& imu, double dt);

  /// Leg-kinematics update for each foot in contact with a valid measurement;
  /// re-anchors the mean of valid feet not in contact. Returns the worst
  /// result over the feet (kOk if no foot was used).
  EkfResult update(const FootMeasurements& feet);

  /// Foot i's stationary contact point moves by `offset_world` on the foot
  /// (a foot starting or ending to pivot on a sole edge): its state moves with
  /// it, the covariance unchanged. RT-safe.
  void shiftContactPoint(int i, const Vec3& offset_world) noexcept {
    if (i >= 0 && i < 2 && offset_world.allFinite()) f_[i] += offset_world;
  }

  /// detectContacts → predict → update, the normal one-tick call.
  EkfResult step(const ImuSample& imu, double dt, const NormalForces& normal_force,
                 const FootMeasurements& feet);

  // --- outputs (RT-safe) ---
  const Vec3& position() const { return p_; }              ///< p_base_world [m]
  const Vec3& velocity() const { return v_; }              ///< v_base_world [m/s]
  Vec3 velocityBase() const { return R_.transpose() * v_; }///< base velocity in the base frame [m/s]
  const Mat3& rotation() const { return R_; }              ///< R_world_base
  Eigen::Quaterniond quaternion() const { return Eigen::Quaterniond(R_).normalized(); }
  /// Bias-corrected angular velocity of the base, base frame [rad/s], from the
  /// last accepted IMU sample and the current bias estimate.
  Vec3 angularVelocity() const { return config_.R_base_imu * (last_gyro_ - b_g_); }
  const Vec3& gyroBias() const { return b_g_; }            ///< IMU frame [rad/s]
  const Vec3& accelBias() const { return b_a_; }           ///< IMU frame [m/s²]
  const Vec3& footPosition(int i) const { return f_[i]; }  ///< p_foot_world[i] [m]
  bool inContact(int i) const { return contact_[i]; }
  /// Seconds left in foot i's impact window (0 when inactive).
  double impactTimeLeft(int i) const { return impact_left_[i]; }
  bool impactActive(int i) const { return impact_left_[i] > 0.0; }
  const StateCov& covariance() const { return P_; }
  const EkfStatus& status() const { return status_; }
  const ContactDetector& contactDetector(int i) const { return detector_[i]; }

 private:
  // predict / update without the covariance conditioning, which step() does
  // once per tick and predict() / update() each do on their own.
  EkfResult propagate(const ImuSample& imu, double dt);
  EkfResult correct(const FootMeasurements& feet, bool& corrected);
  bool updateFoot(int i, const FootKinematics& m, EkfResult& result);
  // f_i = p + R s_i, its correlations dropped, its variance set to `variance` (per axis).
  void reanchorFoot(int i, const FootKinematics& m, const Vec3& variance);
  void conditionCovariance();
  StateCov initialCovariance() const;  // at the current orientation R_

  EkfConfig config_;
  Vec3 g_world_;
  // nominal state
  Vec3 p_{Vec3::Zero()}, v_{Vec3::Zero()};
  Mat3 R_{Mat3::Identity()};
  Feet f_{{Vec3::Zero(), Vec3::Zero()}};
  Vec3 b_g_{Vec3::Zero()}, b_a_{Vec3::Zero()};
  StateCov P_{StateCov::Identity()};
  // scratch (members so the per-tick path keeps big matrices off the stack)
  // The error-state transition is F = I + N with N non-zero only in the
  // position, velocity and attitude rows: F P Fᵀ = P + G + Gᵀ + G Nᵀ, G = N P.
  static constexpr int kMovingRows = 9;
  Eigen::Matrix<double, kMovingRows, kDim> N_{Eigen::Matrix<double, kMovingRows, kDim>::Zero()};
  Eigen::Matrix<double, kMovingRows, kDim> G_{Eigen::Matrix<double, kMovingRows, kDim>::Zero()};
  StateCov tmp_{StateCov::Zero()};
  Eigen::LLT<StateCov> llt_{kDim};
  // inputs / bookkeeping
  Vec3 last_gyro_{Vec3::Zero()};
  FootFlags contact_{{false, false}};
  std::array<double, kNumFeet> impact_left_{{0.0, 0.0}};
  std::array<ContactDetector, kNumFeet> detector_;
  EkfStatus status_{};
};

}  // namespace poise
