// RtConfig loader: YAML (yaml-cpp) → the C++ configuration structs, one
// field table per struct. Every read knows its dotted path so that an error
// names the file, the field, the value and what was expected.
#include "poise/rt/rt_config.hpp"

#include "poise/drivers/udp/udp_socket.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace poise {
namespace rt {

const char* to_string(BusKind k) noexcept { return k == BusKind::kEthercat ? "ethercat" : "can_mit"; }

int BusSection::numActuators() const {
  return kind == BusKind::kEthercat ? static_cast<int>(ethercat.drives.size()) : static_cast<int>(can.motors.size());
}

namespace {

struct Ctx {
  std::string origin;        // file name for messages
  std::filesystem::path dir; // for relative paths
};

std::string show(const YAML::Node& n) {
  if (!n || n.IsNull()) return "null";
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  std::string s = e.c_str();
  return s.size() > 80 ? s.substr(0, 77) + "..." : s;
}

[[noreturn]] void fail(const Ctx& ctx, const std::string& path, const std::string& value, const std::string& expected) {
  throw std::invalid_argument(ctx.origin + ": " + path + " = " + value + ": expected " + expected);
}
[[noreturn]] void fail(const Ctx& ctx, const std::string& path, const YAML::Node& n, const std::string& expected) {
  fail(ctx, path, show(n), expected);
}

std::string child(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
std::string item(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

int editDistance(const std::string& a, const std::string& b) {
  std::vector<int> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    int diag = row[0];
    row[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// ---- scalars and small containers ------------------------------------------------

void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, double& out) {
  if (!n.IsScalar()) fail(ctx, path, n, "a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(ctx, path, n, "a number");
  }
  if (!std::isfinite(v)) fail(ctx, path, n, "a finite number");
  out = v;
}

long long readInteger(const Ctx& ctx, const YAML::Node& n, const std::string& path, long long lo, long long hi) {
  const std::string range = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!n.IsScalar()) fail(ctx, path, n, range);
  long long v = 0;
  try {
    v = n.as<long long>();
  } catch (const YAML::Exception&) {
    fail(ctx, path, n, range);
  }
  if (v < lo || v > hi) fail(ctx, path, n, range);
  return v;
}

void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, int& out) {
  out = static_cast<int>(readInteger(ctx, n, path, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::uint8_t& out) {
  out = static_cast<std::uint8_t>(readInteger(ctx, n, path, 0, 255));
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::uint16_t& out) {
  out = static_cast<std::uint16_t>(readInteger(ctx, n, path, 0, 65535));
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::uint32_t& out) {
  out = static_cast<std::uint32_t>(readInteger(ctx, n, path, 0, 4294967295LL));
}

void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, bool& out) {
  if (!n.IsScalar()) fail(ctx, path, n, "a bool (true / false)");
  try {
    out = n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(ctx, path, n, "a bool (true / false)");
  }
}

void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::string& out) {
  if (!n.IsScalar()) fail(ctx, path, n, "a string");
  out = n.Scalar();
}

template <class Matrix>
void readMatrix(const Ctx& ctx, const YAML::Node& n, const std::string& path, Matrix& out) {
  constexpr int R = Matrix::RowsAtCompileTime, C = Matrix::ColsAtCompileTime;
  const std::string shape = C == 1 ? "a list of " + std::to_string(R) + " numbers"
                                   : "a " + std::to_string(R) + "×" + std::to_string(C) + " list of lists of numbers";
  if (!n.IsSequence() || n.size() != static_cast<std::size_t>(R)) fail(ctx, path, n, shape);
  for (int i = 0; i < R; ++i) {
    const YAML::Node row = n[static_cast<std::size_t>(i)];
    if (C == 1) {
      read(ctx, row, item(path, static_cast<std::size_t>(i)), out(i, 0));
      continue;
    }
    if (!row.IsSequence() || row.size() != static_cast<std::size_t>(C)) fail(ctx, path, n, shape);
    for (int j = 0; j < C; ++j)
      read(ctx, row[static_cast<std::size_t>(j)], item(item(path, static_cast<std::size_t>(i)), static_cast<std::size_t>(j)),
           out(i, j));
  }
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, Vec3& out) { readMatrix(ctx, n, path, out); }
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, Mat3& out) { readMatrix(ctx, n, path, out); }
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, Vec2& out) { readMatrix(ctx, n, path, out); }
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, VecX& out) {
  if (n.IsNull()) {
    out.resize(0);
    return;
  }
  if (!n.IsSequence()) fail(ctx, path, n, "a list of numbers");
  out.resize(static_cast<Eigen::Index>(n.size()));
  for (std::size_t i = 0; i < n.size(); ++i) read(ctx, n[i], item(path, i), out[static_cast<Eigen::Index>(i)]);
}

// Struct readers, declared before the templates that call them (the calls
// are resolved at the template's definition: these types' namespaces are not ours).
#define POISE_DECLARE_READ(T) void read(const Ctx&, const YAML::Node&, const std::string&, T&);
POISE_DECLARE_READ(AnkleChain)
POISE_DECLARE_READ(AnkleGeometry)
POISE_DECLARE_READ(WbcSole)
POISE_DECLARE_READ(WbcAnkle)
POISE_DECLARE_READ(WbcKneeGuard)
POISE_DECLARE_READ(WbcConfig)
POISE_DECLARE_READ(ContactDetectorConfig)
POISE_DECLARE_READ(EkfConfig)
POISE_DECLARE_READ(MomentumCoordinationConfig)
POISE_DECLARE_READ(TorsoAttitudeConfig)
POISE_DECLARE_READ(BalanceControllerConfig)
POISE_DECLARE_READ(can::MitMotorLimits)
POISE_DECLARE_READ(bus::ActuatorChannel)
POISE_DECLARE_READ(bus::CanMotorConfig)
POISE_DECLARE_READ(bus::CanMitBusConfig)
POISE_DECLARE_READ(can::CanUdpConfig)
POISE_DECLARE_READ(can::SocketCanConfig)
POISE_DECLARE_READ(ethercat::DriveScaling)
POISE_DECLARE_READ(bus::EthercatDriveConfig)
POISE_DECLARE_READ(ethercat::Cia402MasterConfig)
POISE_DECLARE_READ(bus::EthercatBusConfig)
POISE_DECLARE_READ(SwingTrajectoryConfig)
POISE_DECLARE_READ(GaitSchedulerConfig)
POISE_DECLARE_READ(WalkingReferenceConfig)
POISE_DECLARE_READ(LipmMpcConfig)
POISE_DECLARE_READ(MpcSchedulerConfig)
POISE_DECLARE_READ(ScheduledCommand)
#undef POISE_DECLARE_READ

template <class T>
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::vector<T>& out);
template <class T, std::size_t N>
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::array<T, N>& out);

void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::map<std::string, double>& out) {
  if (n.IsNull()) {
    out.clear();
    return;
  }
  if (!n.IsMap()) fail(ctx, path, n, "a mapping of name: number");
  out.clear();
  for (const auto& kv : n) {
    const std::string key = kv.first.Scalar();
    read(ctx, kv.second, child(path, key), out[key]);
  }
}

/// A string that must be one of `choices`; returns its index.
int readChoice(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::initializer_list<const char*> choices) {
  std::string expected = "one of";
  for (const char* c : choices) expected += std::string(" ") + c;
  if (!n.IsScalar()) fail(ctx, path, n, expected);
  int i = 0;
  for (const char* c : choices) {
    if (n.Scalar() == c) return i;
    ++i;
  }
  fail(ctx, path, n, expected);
}

void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, ethercat::OperationMode& out) {
  static constexpr ethercat::OperationMode kModes[] = {ethercat::OperationMode::kCyclicSyncTorque,
                                                       ethercat::OperationMode::kCyclicSyncPosition,
                                                       ethercat::OperationMode::kCyclicSyncVelocity};
  out = kModes[readChoice(ctx, n, path, {"cst", "csp", "csv"})];
}

// ---- mappings: one field table per struct -------------------------------------------

/// Reads the listed keys of a YAML mapping; finish() rejects any other key,
/// naming the valid ones and the closest.
class Mapping {
 public:
  Mapping(const Ctx& ctx, const YAML::Node& n, std::string path) : ctx_(ctx), node_(n), path_(std::move(path)) {
    if (n && !n.IsNull() && !n.IsMap()) fail(ctx, path_.empty() ? "(top level)" : path_, n, "a mapping");
  }
  template <class T>
  Mapping& operator()(const char* key, T& target) {
    keys_.emplace_back(key);
    if (node_ && node_.IsMap()) {
      const YAML::Node value = node_[key];
      if (value) read(ctx_, value, child(path_, key), target);
    }
    return *this;
  }
  /// A key read by the caller (declared so that finish() accepts it).
  YAML::Node take(const char* key) {
    keys_.emplace_back(key);
    return node_ && node_.IsMap() ? node_[key] : YAML::Node();
  }
  bool has(const char* key) const { return node_ && node_.IsMap() && node_[key]; }
  void finish() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.Scalar();
      if (std::find(keys_.begin(), keys_.end(), key) != keys_.end()) continue;
      std::string valid, closest;
      int best = 1 << 20;
      for (const auto& k : keys_) {
        valid += (valid.empty() ? "" : ", ") + k;
        const int d = editDistance(key, k);
        if (d < best) best = d, closest = k;
      }
      std::string expected = "a known key (" + valid + ")";
      if (best <= 3) expected += "; did you mean '" + closest + "'?";
      throw std::invalid_argument(ctx_.origin + ": " + child(path_, key) + ": unknown key, expected " + expected);
    }
  }

 private:
  const Ctx& ctx_;
  YAML::Node node_;
  std::string path_;
  std::vector<std::string> keys_;
};

template <class T>
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::vector<T>& out) {
  if (n.IsNull()) {
    out.clear();
    return;
  }
  if (!n.IsSequence()) fail(ctx, path, n, "a list");
  std::vector<T> values(n.size(), out.empty() ? T{} : out.front());
  for (std::size_t i = 0; i < n.size(); ++i) read(ctx, n[i], item(path, i), values[i]);
  out = std::move(values);
}

template <class T, std::size_t N>
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::array<T, N>& out) {
  if (!n.IsSequence() || n.size() != N) fail(ctx, path, n, "a list of " + std::to_string(N));
  for (std::size_t i = 0; i < N; ++i) read(ctx, n[i], item(path, i), out[i]);
}

// robot
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, AnkleChain& c) {
  Mapping m(ctx, n, path);
  m("axis_point_shank", c.axis_point_shank)("axis_dir_shank", c.axis_dir_shank)(
      "crank_zero_dir_shank", c.crank_zero_dir_shank)("crank_radius", c.crank_radius)("rod_length", c.rod_length)(
      "ball_point_foot", c.ball_point_foot);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, AnkleGeometry& g) {
  Mapping m(ctx, n, path);
  m("chain_a", g.chain_a)("chain_b", g.chain_b)("roll_min", g.roll_min)("roll_max", g.roll_max)(
      "pitch_min", g.pitch_min)("pitch_max", g.pitch_max)("crank_min", g.crank_min)("crank_max", g.crank_max);
  m.finish();
}

// controller
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, WbcSole& s) {
  Mapping m(ctx, n, path);
  m("toe", s.toe)("heel", s.heel)("half_width", s.half_width);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, AnkleKind& out) {
  std::string s;
  read(ctx, n, path, s);
  if (s == "parallel")
    out = AnkleKind::kParallel;
  else if (s == "serial")
    out = AnkleKind::kSerial;
  else
    fail(ctx, path, n, "parallel or serial");
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, WbcAnkle& a) {
  Mapping m(ctx, n, path);
  m("roll_joint", a.roll_joint)("pitch_joint", a.pitch_joint)("motor_torque_max", a.motor_torque_max)("kind", a.kind);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, WbcKneeGuard& k) {
  Mapping m(ctx, n, path);
  m("knee_joint", k.knee_joint)("thigh_length", k.thigh_length)("shank_length", k.shank_length)(
      "flexion_at_zero", k.flexion_at_zero);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, WbcConfig& c) {
  Mapping m(ctx, n, path);
  m("w_com", c.w_com)("com_height_weight_ratio", c.com_height_weight_ratio)("kp_com", c.kp_com)(
      "kd_com", c.kd_com)("w_torso", c.w_torso)("kp_torso", c.kp_torso)("kd_torso", c.kd_torso)(
      "w_swing", c.w_swing)("kp_swing", c.kp_swing)("kd_swing", c.kd_swing)(
      "w_posture", c.w_posture)("kp_posture", c.kp_posture)("kd_posture", c.kd_posture)(
      "w_angular_momentum", c.w_angular_momentum)("w_accel_reg", c.w_accel_reg)("w_force_reg", c.w_force_reg)(
      "friction", c.friction)("torsional_friction", c.torsional_friction)("min_normal_force", c.min_normal_force)(
      "friction_force_margin", c.friction_force_margin)(
      "max_normal_force", c.max_normal_force)("cop_margin", c.cop_margin)(
      "level_ground_contacts", c.level_ground_contacts)("sole", c.sole)(
      "limit_horizon", c.limit_horizon)("max_joint_acceleration", c.max_joint_acceleration)(
      "knee_lambda", c.knee_lambda)("torso_frame", c.torso_frame)("ankles", c.ankles)("knees", c.knees)(
      "max_iterations", c.max_iterations)("max_inner_iterations", c.max_inner_iterations)("eps_abs", c.eps_abs)(
      "accept_residual", c.accept_residual)("fallback_decay", c.fallback_decay)(
      "fallback_damping", c.fallback_damping);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, ContactDetectorConfig& c) {
  Mapping m(ctx, n, path);
  m("force_on", c.force_on)("force_off", c.force_off)("dwell_ticks", c.dwell_ticks);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, EkfConfig& c) {
  Mapping m(ctx, n, path);
  m("gyro_noise", c.gyro_noise)("accel_noise", c.accel_noise)("gyro_bias_walk", c.gyro_bias_walk)(
      "accel_bias_walk", c.accel_bias_walk)("gravity", c.gravity)("R_base_imu", c.R_base_imu)(
      "p_imu_base", c.p_imu_base)("foot_contact_noise", c.foot_contact_noise)("foot_swing_noise", c.foot_swing_noise)(
      "foot_swing_max_std", c.foot_swing_max_std)("kinematics_noise_floor", c.kinematics_noise_floor)(
      "impact_window", c.impact_window)("impact_foot_noise_scale", c.impact_foot_noise_scale)(
      "impact_accel_noise_scale", c.impact_accel_noise_scale)("contact", c.contact)(
      "init_position_std", c.init_position_std)("init_velocity_std", c.init_velocity_std)(
      "init_orientation_std", c.init_orientation_std)("init_yaw_std", c.init_yaw_std)(
      "init_foot_std", c.init_foot_std)("init_gyro_bias_std", c.init_gyro_bias_std)(
      "init_accel_bias_std", c.init_accel_bias_std)("covariance_floor", c.covariance_floor)("dt_max", c.dt_max)(
      "slip_gate_nis", c.slip_gate_nis)("slip_reanchor_std", c.slip_reanchor_std);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, MomentumCoordinationConfig& c) {
  Mapping m(ctx, n, path);
  m("enabled", c.enabled)("threshold_ratio", c.threshold_ratio)("momentum_damping", c.momentum_damping)(
      "max_rate", c.max_rate)("horizon", c.horizon)("q_momentum", c.q_momentum)("q_posture", c.q_posture)(
      "velocity_limit_fraction", c.velocity_limit_fraction)("wbc_angular_momentum_weight",
                                                            c.wbc_angular_momentum_weight)("joints", c.joints);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, TorsoAttitudeConfig& c) {
  Mapping m(ctx, n, path);
  m("enabled", c.enabled)("kp", c.kp)("kd", c.kd)("ki", c.ki)("integral_limit", c.integral_limit)("max_rate", c.max_rate);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, PushRecoveryConfig& c) {
  Mapping m(ctx, n, path);
  m("enabled", c.enabled)("trigger_margin", c.trigger_margin)("hold_time", c.hold_time)("engage_time", c.engage_time)(
      "release_time", c.release_time)(
      "torso_weight_scale", c.torso_weight_scale)("posture_weight_scale", c.posture_weight_scale)(
      "angular_momentum_weight_scale", c.angular_momentum_weight_scale)(
      "held_roll_momentum_weight_scale", c.held_roll_momentum_weight_scale)(
      "held_roll_momentum_damping", c.held_roll_momentum_damping)("com_weight_scale", c.com_weight_scale)(
      "com_kp_scale", c.com_kp_scale)("com_kd_scale", c.com_kd_scale);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, BalanceControllerConfig& c) {
  Mapping m(ctx, n, path);
  for (const char* robot_key : {"actuator_names", "ankle_geometry"})
    if (m.has(robot_key))
      fail(ctx, child(path, robot_key), n[robot_key], std::string("no value here: it comes from robot.") + robot_key);
  m.take("actuator_names");
  m.take("ankle_geometry");
  m("wbc", c.wbc)("ekf", c.ekf)("momentum", c.momentum)("torso_attitude", c.torso_attitude)(
      "push_recovery", c.push_recovery)("dt", c.dt)(
      "hold_double_support", c.hold_double_support)("damping_kd", c.damping_kd)("kinematics_std", c.kinematics_std);
  m.finish();
}

// bus
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, can::MitMotorLimits& l) {
  Mapping m(ctx, n, path);
  m("p_min", l.p_min)("p_max", l.p_max)("v_min", l.v_min)("v_max", l.v_max)("kp_max", l.kp_max)("kd_max", l.kd_max)(
      "t_min", l.t_min)("t_max", l.t_max);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, bus::ActuatorChannel& c) {
  Mapping m(ctx, n, path);
  m("direction", c.direction)("zero_offset", c.zero_offset)("torque_limit", c.torque_limit)(
      "damping_kd", c.damping_kd);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, bus::CanMotorConfig& c) {
  Mapping m(ctx, n, path);
  m("can_id", c.can_id)("limits", c.limits)("channel", c.channel);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, bus::CanMitBusConfig& c) {
  Mapping m(ctx, n, path);
  m("motors", c.motors)("imu", c.imu)("foot_ft", c.foot_ft)("sensor_base_id", c.sensor_base_id)(
      "read_timeout_us", c.read_timeout_us)("enter_motor_mode_on_open", c.enter_motor_mode_on_open);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, can::CanUdpConfig& c) {
  Mapping m(ctx, n, path);
  m("local_address", c.local_address)("local_port", c.local_port)("remote_address", c.remote_address)(
      "remote_port", c.remote_port)("receive_buffer_bytes", c.receive_buffer_bytes)(
      "send_buffer_bytes", c.send_buffer_bytes);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, can::SocketCanConfig& c) {
  Mapping m(ctx, n, path);
  m("interface", c.interface_name);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, ethercat::DriveScaling& s) {
  Mapping m(ctx, n, path);
  m("counts_per_rad", s.counts_per_rad)("velocity_counts_per_rad_s", s.velocity_counts_per_rad_s)(
      "rated_torque", s.rated_torque)("kp_scale", s.kp_scale)("kd_scale", s.kd_scale);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, bus::EthercatDriveConfig& d) {
  Mapping m(ctx, n, path);
  m("scaling", d.scaling)("channel", d.channel);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, ethercat::Cia402MasterConfig& c) {
  Mapping m(ctx, n, path);
  m("auto_fault_reset", c.auto_fault_reset)("fault_reset_pulse_ticks", c.fault_reset_pulse_ticks)(
      "wait_for_mode", c.wait_for_mode);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, bus::EthercatBusConfig& c) {
  Mapping m(ctx, n, path);
  m("bind_address", c.bind_address)("bind_port", c.bind_port)("slave_address", c.slave_address)(
      "slave_port", c.slave_port)("logical_address", c.logical_address)("drives", c.drives)("imu", c.imu)(
      "foot_ft", c.foot_ft)("read_timeout_us", c.read_timeout_us)("mode", c.mode)("cia402", c.cia402)(
      "open_check_timeout_us", c.open_check_timeout_us);
  m.finish();
}

// walking (the keys are the Python bindings' names: `poise rt-config` writes them from the robot)
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, SwingTrajectoryConfig& c) {
  Mapping m(ctx, n, path);
  m("apex_height", c.apex_height)("apex_phase", c.apex_phase)("horizontal_finish_phase", c.horizontal_finish_phase)(
      "touchdown_descent_speed", c.touchdown_descent_speed)("late_descent_speed", c.late_descent_speed)(
      "late_descent_acceleration", c.late_descent_acceleration)("max_late_descent", c.max_late_descent)(
      "min_retarget_time", c.min_retarget_time);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, GaitSchedulerConfig& c) {
  Mapping m(ctx, n, path);
  m("single_support_duration", c.single_support_duration)("double_support_duration", c.double_support_duration)(
      "start_shift_duration", c.start_shift_duration)("load_ramp_duration", c.load_ramp_duration)(
      "unload_ramp_duration", c.unload_ramp_duration)("full_normal_force", c.full_normal_force)(
      "min_touchdown_fraction", c.min_touchdown_fraction)("touchdown_tolerance", c.touchdown_tolerance)(
      "on_schedule_window", c.on_schedule_window)("max_late_duration", c.max_late_duration)("swing", c.swing)(
      "contact", c.contact);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, WalkingReferenceConfig& c) {
  Mapping m(ctx, n, path);
  m("gait", c.gait)("gravity", c.gravity)("z_com", c.z_com)("step_duration", c.step_duration)(
      "zmp_offset_sole", c.zmp_offset_sole)("stop_duration", c.stop_duration)(
      "swing_target_depth", c.swing_target_depth)("swing_depth_per_step_length", c.swing_depth_per_step_length)(
      "swing_depth_step_length", c.swing_depth_step_length)("ft_sensor_height", c.ft_sensor_height)(
      "walking_com_lowering", c.walking_com_lowering)("posture_offset_walking", c.posture_offset_walking)(
      "arm_swing", c.arm_swing)("walking_torso_weight_scale", c.walking_torso_weight_scale)(
      "walking_posture_weight_scale", c.walking_posture_weight_scale)(
      "walking_com_weight_scale", c.walking_com_weight_scale)(
      "walking_com_kp_scale_sagittal", c.walking_com_kp_scale_sagittal)(
      "walking_com_kd_scale_sagittal", c.walking_com_kd_scale_sagittal)(
      "walking_com_kp_scale_lateral", c.walking_com_kp_scale_lateral)(
      "walking_com_kd_scale_lateral", c.walking_com_kd_scale_lateral)(
      "ground_follow_frequency", c.ground_follow_frequency)(
      "angular_momentum_compensation", c.angular_momentum_compensation)(
      "compensation_cutoff_frequency", c.compensation_cutoff_frequency)(
      "compensation_max_acceleration", c.compensation_max_acceleration)("max_normal_force", c.max_normal_force);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, VelocityCost& out) {
  out = readChoice(ctx, n, path, {"step_average", "boundary"}) == 0 ? VelocityCost::kStepAverage : VelocityCost::kBoundary;
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, LipmMpcConfig& c) {
  Mapping m(ctx, n, path);
  m("gravity", c.gravity)("z_com", c.z_com)("horizon_steps", c.horizon_steps)("step_duration", c.step_duration)(
      "q_velocity", c.q_velocity)("r_zmp", c.r_zmp)("max_step_length", c.max_step_length)("step_width", c.step_width)(
      "min_step_width", c.min_step_width)("max_step_width", c.max_step_width)("velocity_cost", c.velocity_cost)(
      "planned_step_fraction", c.planned_step_fraction)("command_saturation", c.command_saturation)(
      "max_step_yaw", c.max_step_yaw)("warm_start", c.warm_start)("qp_eps_abs", c.qp_eps_abs)(
      "qp_max_iter", c.qp_max_iter);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, MpcSchedulerConfig& c) {
  Mapping m(ctx, n, path);
  m("period", c.period)("state_feedback", c.state_feedback)("liftoff_feedback", c.liftoff_feedback)(
      "command_acceleration", c.command_acceleration)("stop_steps", c.stop_steps);
  m.finish();
}
void read(const Ctx& ctx, const YAML::Node& n, const std::string& path, ScheduledCommand& c) {
  Mapping m(ctx, n, path);
  if (!m.has("t")) fail(ctx, child(path, "t"), n["t"], "the command's time [s] since poise_rt's start");
  m("t", c.t)("walk", c.walk)("vx", c.command.forward)("vy", c.command.lateral)("wz", c.command.yaw_rate);
  m.finish();
  if (!(c.t >= 0.0)) fail(ctx, child(path, "t"), n["t"], "a time ≥ 0 s");
}

// ---- sections ----------------------------------------------------------------------------

std::string resolvePath(const Ctx& ctx, const std::string& p) {
  if (p.empty()) return p;
  std::filesystem::path fp(p);
  if (fp.is_relative()) fp = ctx.dir / fp;
  return fp.lexically_normal().string();
}

void readRobot(const Ctx& ctx, const YAML::Node& n, RobotSection& r) {
  if (!n) fail(ctx, "robot", n, "a mapping (urdf, actuator_names, ankle_geometry, ...)");
  Mapping m(ctx, n, "robot");
  std::map<std::string, double> armature;
  m("urdf", r.urdf_path)("mjcf", r.mjcf_path)("contact_frames", r.model.contact_frames)("armature", armature)(
      "actuator_names", r.actuator_names)("ankle_geometry", r.ankle_geometry);
  m.finish();
  r.model.armature.assign(armature.begin(), armature.end());
  if (r.urdf_path.empty()) fail(ctx, "robot.urdf", n["urdf"], "the path of the control model's URDF");
  r.urdf_path = resolvePath(ctx, r.urdf_path);
  if (!std::filesystem::is_regular_file(r.urdf_path)) fail(ctx, "robot.urdf", r.urdf_path, "an existing file");
  r.mjcf_path = resolvePath(ctx, r.mjcf_path);
  if (r.actuator_names.empty()) fail(ctx, "robot.actuator_names", n["actuator_names"], "a non-empty list of names");
  if (r.model.contact_frames.size() != 2)
    fail(ctx, "robot.contact_frames", n["contact_frames"], "two frame names (left, right sole)");
}

// A parallel ankle's linkage must assemble (a serial ankle's geometry is unused).
void checkAnkleGeometry(const Ctx& ctx, const RobotSection& r, const WbcConfig& wbc) {
  for (std::size_t side = 0; side < 2; ++side) {
    if (wbc.ankles[side].kind != AnkleKind::kParallel) continue;
    try {
      ParallelAnkle check(r.ankle_geometry[side]);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(ctx.origin + ": " + item("robot.ankle_geometry", side) + ": " + e.what());
    }
  }
}

void readBus(const Ctx& ctx, const YAML::Node& n, BusSection& b) {
  if (!n) fail(ctx, "bus", n, "a mapping with kind: can_mit | ethercat");
  Mapping m(ctx, n, "bus");
  const YAML::Node kind = m.take("kind");
  if (!kind) fail(ctx, "bus.kind", kind, "can_mit or ethercat");
  b.kind = readChoice(ctx, kind, "bus.kind", {"can_mit", "ethercat"}) == 0 ? BusKind::kCanMit : BusKind::kEthercat;
  const YAML::Node transport = m.take("transport");
  if (transport)
    b.transport = readChoice(ctx, transport, "bus.transport", {"udp", "socketcan"}) == 0 ? CanTransportKind::kUdp
                                                                                        : CanTransportKind::kSocketCan;
  m("can", b.can)("can_udp", b.can_udp)("socketcan", b.socketcan)("ethercat", b.ethercat);
  m.finish();
  try {
    if (b.kind == BusKind::kCanMit) {
      b.can.validate();
    } else {
      b.ethercat.validate();
    }
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(ctx.origin + ": bus." + (b.kind == BusKind::kCanMit ? "can" : "ethercat") + ": " +
                                e.what());
  }
  if (b.kind == BusKind::kCanMit && b.transport == CanTransportKind::kUdp) {
    if (b.can_udp.local_port == 0)
      fail(ctx, "bus.can_udp.local_port", "0", "a fixed port in [1, 65535] (the robot sends there)");
    if (b.can_udp.remote_port == 0)
      fail(ctx, "bus.can_udp.remote_port", "0", "the robot's port in [1, 65535]");
  }
  if (b.kind == BusKind::kEthercat && b.ethercat.slave_port == 0)
    fail(ctx, "bus.ethercat.slave_port", "0", "the slaves' port in [1, 65535]");
}

void readSafety(const Ctx& ctx, const YAML::Node& n, SafetySection& s) {
  Mapping m(ctx, n, "safety");
  m("watchdog_timeout", s.watchdog_timeout)("device_timeout", s.device_timeout)("max_base_tilt", s.max_base_tilt)(
      "fault_ticks_to_damping", s.fault_ticks_to_damping)("fallback_ticks_to_damping", s.fallback_ticks_to_damping)(
      "encoder_range_margin", s.encoder_range_margin);
  m.finish();
  if (s.fallback_ticks_to_damping < 1)
    fail(ctx, "safety.fallback_ticks_to_damping", std::to_string(s.fallback_ticks_to_damping), "an integer ≥ 1");
  if (!(s.encoder_range_margin >= 0.0))
    fail(ctx, "safety.encoder_range_margin", std::to_string(s.encoder_range_margin), "an angle ≥ 0 rad");
  if (!(s.watchdog_timeout > 0.0 && s.watchdog_timeout <= 1.0))
    fail(ctx, "safety.watchdog_timeout", std::to_string(s.watchdog_timeout), "a time in (0, 1] s");
  if (!(s.device_timeout >= s.watchdog_timeout && s.device_timeout <= 1.0))
    fail(ctx, "safety.device_timeout", std::to_string(s.device_timeout), "a time in [watchdog_timeout, 1] s");
  if (!(s.max_base_tilt > 0.0 && s.max_base_tilt <= M_PI / 2))
    fail(ctx, "safety.max_base_tilt", std::to_string(s.max_base_tilt), "an angle in (0, π/2] rad");
  if (s.fault_ticks_to_damping < 1)
    fail(ctx, "safety.fault_ticks_to_damping", std::to_string(s.fault_ticks_to_damping), "an integer ≥ 1");
}

void readLoop(const Ctx& ctx, const YAML::Node& n, LoopSection& l) {
  Mapping m(ctx, n, "loop");
  const YAML::Node clock = m.take("clock");
  if (clock) l.clock = readChoice(ctx, clock, "loop.clock", {"realtime", "bus"}) == 0 ? LoopClock::kRealtime : LoopClock::kBus;
  m("period", l.period)("priority", l.priority)("cpu", l.cpu)("lock_memory", l.lock_memory)("duration", l.duration)(
      "enable_timeout", l.enable_timeout)("calibrate", l.calibrate)("stand_up", l.stand_up)(
      "stand_hold", l.stand_hold)("stand_kp", l.stand_kp)("stand_kd", l.stand_kd)("stand_pose", l.stand_pose)(
      "damping_time", l.damping_time)("log", l.log_path)("log_capacity", l.log_capacity);
  m.finish();
  auto check = [&](const char* key, double v, bool ok, const char* expected) {
    if (!ok) fail(ctx, child("loop", key), std::to_string(v), expected);
  };
  check("period", l.period, l.period > 0.0 && l.period <= 0.1, "a tick in (0, 0.1] s");
  check("priority", l.priority, l.priority >= 0 && l.priority <= 99, "0 (no SCHED_FIFO) or 1..99");
  check("cpu", l.cpu, l.cpu >= -1, "−1 (no affinity) or a CPU index ≥ 0");
  check("duration", l.duration, l.duration >= 0.0, "≥ 0 s (0 = until a signal)");
  check("enable_timeout", l.enable_timeout, l.enable_timeout > 0.0 && l.enable_timeout <= 60.0, "a time in (0, 60] s");
  check("calibrate", l.calibrate, l.calibrate >= 0.0 && l.calibrate <= 60.0, "a time in [0, 60] s");
  check("stand_up", l.stand_up, l.stand_up >= 0.0 && l.stand_up <= 60.0, "a time in [0, 60] s");
  check("stand_hold", l.stand_hold, l.stand_hold >= 0.0 && l.stand_hold <= 60.0, "a time in [0, 60] s");
  check("stand_kp", l.stand_kp, l.stand_kp >= 0.0, "a gain ≥ 0 N·m/rad");
  check("stand_kd", l.stand_kd, l.stand_kd >= 0.0, "a gain ≥ 0 N·m·s/rad");
  check("damping_time", l.damping_time, l.damping_time >= 0.0 && l.damping_time <= 60.0, "a time in [0, 60] s");
  const bool pow2 = l.log_capacity >= 16 && l.log_capacity <= (1 << 22) && (l.log_capacity & (l.log_capacity - 1)) == 0;
  check("log_capacity", l.log_capacity, pow2, "a power of two in [16, 4194304]");
}

// Rethrows a nested validate()'s message with the file and the YAML path of its section.
template <class F>
void validated(const Ctx& ctx, const char* section, F&& check) {
  try {
    check();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(ctx.origin + ": " + section + ": " + e.what());
  }
}

void readWalking(const Ctx& ctx, const YAML::Node& n, WalkingSection& w) {
  Mapping m(ctx, n, "walking");
  m("enabled", w.enabled)("min_balancing", w.min_balancing)("max_plan_age", w.max_plan_age)("cpu", w.cpu)(
      "priority", w.priority)("scheduler", w.scheduler)("mpc", w.mpc)("reference", w.reference);
  m.finish();
  if (!(w.min_balancing >= 0.0 && w.min_balancing <= 60.0))
    fail(ctx, "walking.min_balancing", std::to_string(w.min_balancing), "a time in [0, 60] s");
  if (w.cpu < -1) fail(ctx, "walking.cpu", std::to_string(w.cpu), "−1 (no affinity) or a CPU index ≥ 0");
  if (w.priority < 0 || w.priority > 98)
    fail(ctx, "walking.priority", std::to_string(w.priority), "0 (the default scheduler) or 1..98 (below loop.priority)");
  validated(ctx, "walking.scheduler", [&] { w.scheduler.validate(); });
  if (!(w.max_plan_age >= 2.0 * w.scheduler.period && w.max_plan_age <= 1.0))
    fail(ctx, "walking.max_plan_age", std::to_string(w.max_plan_age), "a time in [2 × walking.scheduler.period, 1] s");
  if (!w.enabled) return;
  validated(ctx, "walking.mpc", [&] { w.mpc.validate(); });
  validated(ctx, "walking.reference", [&] { w.reference.validate(); });
  // the scheduler's own consistency checks (T_ss + T_ds = T_s, z_com, horizon)
  validated(ctx, "walking", [&] {
    LipmMpc mpc(w.mpc);
    PlanMailbox box(w.mpc.horizon_steps);
    MpcScheduler check(w.scheduler, mpc, w.reference, box);
  });
}

void readCommands(const Ctx& ctx, const YAML::Node& n, CommandsSection& c) {
  Mapping m(ctx, n, "commands");
  m("address", c.address)("port", c.port)("timeout", c.timeout)("schedule", c.schedule);
  m.finish();
  if (!(c.timeout > 0.0 && c.timeout <= 10.0)) fail(ctx, "commands.timeout", std::to_string(c.timeout), "a time in (0, 10] s");
  validated(ctx, "commands.address", [&] { udp::parseIpv4(c.address, "commands.address"); });
  for (std::size_t i = 1; i < c.schedule.size(); ++i)
    if (c.schedule[i].t < c.schedule[i - 1].t)
      fail(ctx, item("commands.schedule", i) + ".t", std::to_string(c.schedule[i].t),
           "a time ≥ the previous entry's (" + std::to_string(c.schedule[i - 1].t) + " s)");
}

RtConfig parseTree(const YAML::Node& root, const Ctx& ctx) {
  RtConfig c;
  Mapping top(ctx, root, "");
  readRobot(ctx, top.take("robot"), c.robot);
  if (const YAML::Node controller = top.take("controller")) read(ctx, controller, "controller", c.controller);
  readBus(ctx, top.take("bus"), c.bus);
  readSafety(ctx, top.take("safety"), c.safety);
  readLoop(ctx, top.take("loop"), c.loop);
  readWalking(ctx, top.take("walking"), c.walking);
  readCommands(ctx, top.take("commands"), c.commands);
  top.finish();

  checkAnkleGeometry(ctx, c.robot, c.controller.wbc);
  c.controller.actuator_names = c.robot.actuator_names;
  c.controller.ankle_geometry = c.robot.ankle_geometry;
  try {
    c.controller.validate();
  } catch (const std::invalid_argument& e) {
    std::string msg = e.what();
    for (const auto& [cpp, yaml] : std::initializer_list<std::pair<const char*, const char*>>{
             {"BalanceControllerConfig.", "controller."}, {"WbcConfig.", "controller.wbc."}, {"EkfConfig.", "controller.ekf."}})
      if (msg.rfind(cpp, 0) == 0) msg = yaml + msg.substr(std::string(cpp).size());
    throw std::invalid_argument(ctx.origin + ": " + msg);
  }
  const int n = static_cast<int>(c.robot.actuator_names.size());
  if (c.bus.numActuators() != n)
    fail(ctx, c.bus.kind == BusKind::kCanMit ? "bus.can.motors" : "bus.ethercat.drives",
         std::to_string(c.bus.numActuators()) + " entries",
         "one per robot.actuator_names (" + std::to_string(n) + ")");
  if (std::abs(c.loop.period - c.controller.dt) > 1e-12)
    fail(ctx, "loop.period", std::to_string(c.loop.period), "controller.dt (" + std::to_string(c.controller.dt) + " s)");
  if (c.walking.priority > 0 && c.loop.priority > 0 && c.walking.priority >= c.loop.priority)
    fail(ctx, "walking.priority", std::to_string(c.walking.priority),
         "below loop.priority (" + std::to_string(c.loop.priority) + "): the tick must preempt the MPC thread");
  for (const auto& [name, angle] : c.loop.stand_pose) {
    (void)angle;
    if (std::find(c.robot.actuator_names.begin(), c.robot.actuator_names.end(), name) == c.robot.actuator_names.end())
      fail(ctx, child("loop.stand_pose", name), std::to_string(angle), "a key that is one of robot.actuator_names");
  }
  return c;
}

}  // namespace

RtConfig parseRtConfig(const std::string& yaml_text, const std::string& origin) {
  Ctx ctx{origin, std::filesystem::absolute(std::filesystem::path(origin)).parent_path()};
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(origin + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw std::invalid_argument(origin + ": expected a mapping with robot, bus, ... at the top level");
  RtConfig c = parseTree(root, ctx);
  c.source_path = std::filesystem::absolute(std::filesystem::path(origin)).lexically_normal().string();
  return c;
}

RtConfig loadRtConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the configuration file");
  std::stringstream text;
  text << in.rdbuf();
  return parseRtConfig(text.str(), path);
}

}  // namespace rt
}  // namespace poise
