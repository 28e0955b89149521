// MujocoRobot — see poise/sim/mujoco_robot.hpp.
#include "poise/sim/mujoco_robot.hpp"

#include "poise/common/config_error.hpp"
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace poise::sim {
namespace {

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

const char* sensorTypeName(int t) {
  switch (t) {
    case mjSENS_JOINTPOS: return "jointpos";
    case mjSENS_JOINTVEL: return "jointvel";
    case mjSENS_GYRO: return "gyro";
    case mjSENS_ACCELEROMETER: return "accelerometer";
    case mjSENS_FORCE: return "force";
    case mjSENS_TORQUE: return "torque";
    default: return "other";
  }
}

inline double sanitize(double x, std::uint64_t& bad) {
  if (std::isfinite(x)) return x;
  ++bad;
  return 0.0;
}

}  // namespace

// ------------------------------------------------------------------ options
void MujocoRobotOptions::validate() const {
  if (xml.empty()) throw std::invalid_argument("MujocoRobotOptions.xml is empty: expected MJCF text");
  if (!(std::isfinite(timestep) && (timestep == 0.0 || (timestep > 0.0 && timestep <= 0.1))))
    throw std::invalid_argument("MujocoRobotOptions.timestep = " + fmt(timestep) +
                                ": expected 0 (keep the XML's) or a value in (0, 0.1] s");
  requireConfig(gyro_noise >= 0.0, "MujocoRobotOptions", "gyro_noise", gyro_noise, "a finite value >= 0 (a standard deviation)");
  requireConfig(accel_noise >= 0.0, "MujocoRobotOptions", "accel_noise", accel_noise, "a finite value >= 0 (a standard deviation)");
  requireConfig(encoder_position_noise >= 0.0, "MujocoRobotOptions", "encoder_position_noise", encoder_position_noise, "a finite value >= 0 (a standard deviation)");
  requireConfig(encoder_velocity_noise >= 0.0, "MujocoRobotOptions", "encoder_velocity_noise", encoder_velocity_noise, "a finite value >= 0 (a standard deviation)");
  requireConfig(ft_force_noise >= 0.0, "MujocoRobotOptions", "ft_force_noise", ft_force_noise, "a finite value >= 0 (a standard deviation)");
  requireConfig(ft_torque_noise >= 0.0, "MujocoRobotOptions", "ft_torque_noise", ft_torque_noise, "a finite value >= 0 (a standard deviation)");
  if (latency_ticks < 0 || latency_ticks > 1000)
    throw std::invalid_argument("MujocoRobotOptions.latency_ticks = " + std::to_string(latency_ticks) +
                                ": expected an integer in [0, 1000]");
  if (foot_friction && !(std::isfinite(*foot_friction) && *foot_friction > 0.0 && *foot_friction <= 10.0))
    throw std::invalid_argument("MujocoRobotOptions.foot_friction = " + fmt(*foot_friction) +
                                ": expected a value in (0, 10] (or unset to keep the XML's)");
}

// ------------------------------------------------------------------ construction
MujocoRobot::MujocoRobot(MujocoRobotOptions options) : options_(std::move(options)) {
  options_.validate();
  char err[1024] = "";
  mjSpec* spec = mj_parseXMLString(options_.xml.c_str(), nullptr, err, sizeof(err));
  if (!spec) throw std::runtime_error(std::string("MujocoRobot: cannot parse the MJCF: ") + err);
  model_ = mj_compile(spec, nullptr);
  if (!model_) {
    const char* e = mjs_getError(spec);
    std::string msg = std::string("MujocoRobot: cannot compile the MJCF: ") + (e ? e : "unknown error");
    mj_deleteSpec(spec);
    throw std::runtime_error(msg);
  }
  mj_deleteSpec(spec);
  data_ = mj_makeData(model_);
  if (!data_) {
    mj_deleteModel(model_);
    throw std::runtime_error("MujocoRobot: mj_makeData failed (out of memory?)");
  }
  try {
    if (options_.timestep > 0.0) model_->opt.timestep = options_.timestep;
    const int sub = mj_name2id(model_, mjOBJ_NUMERIC, "poise_substeps");
    if (sub >= 0) {
      const double v = model_->numeric_size[sub] == 1 ? model_->numeric_data[model_->numeric_adr[sub]] : -1.0;
      if (!(v >= 1.0 && v <= 100.0 && v == std::floor(v)))
        throw std::invalid_argument("MujocoRobot: the MJCF's numeric poise_substeps = " + fmt(v) +
                                    ": expected one integer in [1, 100] (physics steps per tick)");
      substeps_ = static_cast<int>(v);
    }
    resolveNames();
    if (options_.drive == ActuatorDrive::kPosition) {
      requirePerName("MujocoRobotOptions", "servo_kp", options_.servo_kp, actuator_names_, false, "N·m/rad");
      requirePerName("MujocoRobotOptions", "servo_kd", options_.servo_kd, actuator_names_, false, "N·m·s/rad");
    }
    if (options_.foot_friction) {
      for (int g : sole_geom_) {
        model_->geom_friction[3 * g] = *options_.foot_friction;
        model_->geom_priority[g] = std::max(model_->geom_priority[g], model_->geom_priority[floor_geom_] + 1);
      }
    }
    const int slots = options_.latency_ticks + 1;
    ring_.resize(slots);
    for (Slot& s : ring_) {
      s.torque.setZero(nu_);
      s.position.setZero(nu_);
      s.velocity.setZero(nu_);
      s.kp.setZero(nu_);
      s.kd.setZero(nu_);
    }
    reset();
  } catch (...) {
    mj_deleteData(data_);
    mj_deleteModel(model_);
    throw;
  }
}

MujocoRobot::~MujocoRobot() {
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
}

int MujocoRobot::sensorAdr(const std::string& name, int expected_type, int dim) const {
  const int id = mj_name2id(model_, mjOBJ_SENSOR, name.c_str());
  if (id < 0) throw std::invalid_argument("MujocoRobot: the MJCF has no sensor named '" + name + "'");
  if (model_->sensor_type[id] != expected_type || model_->sensor_dim[id] != dim)
    throw std::invalid_argument("MujocoRobot: sensor '" + name + "' is of type " +
                                sensorTypeName(model_->sensor_type[id]) + " (dim " +
                                std::to_string(model_->sensor_dim[id]) + "), expected " +
                                sensorTypeName(expected_type) + " (dim " + std::to_string(dim) + ")");
  return model_->sensor_adr[id];
}

int MujocoRobot::bodyId(const std::string& name) const {
  const int id = mj_name2id(model_, mjOBJ_BODY, name.c_str());
  if (id < 0) throw std::invalid_argument("MujocoRobot: the MJCF has no body named '" + name + "'");
  return id;
}

void MujocoRobot::resolveNames() {
  const mjModel* m = model_;
  nu_ = static_cast<int>(m->nu);
  actuator_names_.clear();
  ctrl_lo_.resize(nu_);
  ctrl_hi_.resize(nu_);
  act_qpos_adr_.assign(nu_, -1);
  act_dof_adr_.assign(nu_, -1);
  enc_pos_adr_.assign(nu_, -1);
  enc_vel_adr_.assign(nu_, -1);
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < nu_; ++i) {
    const char* an = mj_id2name(m, mjOBJ_ACTUATOR, i);
    const std::string aname = an ? an : ("actuator#" + std::to_string(i));
    actuator_names_.push_back(aname);
    if (m->actuator_trntype[i] != mjTRN_JOINT)
      throw std::invalid_argument("MujocoRobot: actuator '" + aname + "' does not drive a joint (only joint motors are supported)");
    const int j = m->actuator_trnid[2 * i];
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE)
      throw std::invalid_argument("MujocoRobot: actuator '" + aname + "' drives a joint that is not a hinge or slide");
    const double gear = m->actuator_gear[6 * m->actuator_outadr[i]];
    if (gear != 1.0)
      throw std::invalid_argument("MujocoRobot: actuator '" + aname + "' has gear " + fmt(gear) +
                                  ": expected 1 (ctrl = torque)");
    act_qpos_adr_[i] = m->jnt_qposadr[j];
    act_dof_adr_[i] = m->jnt_dofadr[j];
    if (m->actuator_ctrllimited[i]) {
      ctrl_lo_[i] = m->actuator_ctrlrange[2 * i];
      ctrl_hi_[i] = m->actuator_ctrlrange[2 * i + 1];
    } else {
      ctrl_lo_[i] = -inf;
      ctrl_hi_[i] = inf;
    }
    const char* jn = mj_id2name(m, mjOBJ_JOINT, j);
    const std::string jname = jn ? jn : "";
    enc_pos_adr_[i] = sensorAdr("enc_pos_" + jname, mjSENS_JOINTPOS, 1);
    enc_vel_adr_[i] = sensorAdr("enc_vel_" + jname, mjSENS_JOINTVEL, 1);
    for (const char* prefix : {"enc_pos_", "enc_vel_"}) {
      const int sid = mj_name2id(m, mjOBJ_SENSOR, (prefix + jname).c_str());
      if (m->sensor_objid[sid] != j)
        throw std::invalid_argument("MujocoRobot: sensor '" + std::string(prefix) + jname +
                                    "' is not attached to joint '" + jname + "'");
    }
  }
  gyro_adr_ = sensorAdr("imu_gyro", mjSENS_GYRO, 3);
  accel_adr_ = sensorAdr("imu_accel", mjSENS_ACCELEROMETER, 3);
  const char* sides[2] = {"left", "right"};
  for (int s = 0; s < 2; ++s) {
    const std::string side = sides[s];
    ft_force_adr_[s] = sensorAdr(side + "_ft_force", mjSENS_FORCE, 3);
    ft_torque_adr_[s] = sensorAdr(side + "_ft_torque", mjSENS_TORQUE, 3);
    const std::string site = side + "_ft";
    if (mj_name2id(m, mjOBJ_SITE, site.c_str()) < 0)
      throw std::invalid_argument("MujocoRobot: the MJCF has no site named '" + site + "'");
    const std::string geom = side + "_sole_geom";
    sole_geom_[s] = mj_name2id(m, mjOBJ_GEOM, geom.c_str());
    if (sole_geom_[s] < 0) throw std::invalid_argument("MujocoRobot: the MJCF has no geom named '" + geom + "'");
    sole_body_[s] = m->geom_bodyid[sole_geom_[s]];
    for (int a = 0; a < 2; ++a) {  // roll, pitch
      const std::string& configured = options_.ankle_joints[static_cast<std::size_t>(2 * s + a)];
      const std::string jname = configured.empty() ? side + (a == 0 ? "_ankle_roll" : "_ankle_pitch") : configured;
      const int j = mj_name2id(m, mjOBJ_JOINT, jname.c_str());
      if (j < 0) throw std::invalid_argument("MujocoRobot: the MJCF has no joint named '" + jname + "'");
      (a == 0 ? ankle_roll_qadr_ : ankle_pitch_qadr_)[s] = m->jnt_qposadr[j];
    }
  }
  if (mj_name2id(m, mjOBJ_SITE, "imu") < 0) throw std::invalid_argument("MujocoRobot: the MJCF has no site named 'imu'");
  floor_geom_ = mj_name2id(m, mjOBJ_GEOM, "floor");
  if (floor_geom_ < 0) throw std::invalid_argument("MujocoRobot: the MJCF has no geom named 'floor'");
  root_body_ = m->nbody > 1 ? 1 : 0;
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] == mjJNT_FREE) {
      root_body_ = m->jnt_bodyid[j];
      break;
    }
  }
}

// ------------------------------------------------------------------ description
double MujocoRobot::timestep() const { return model_->opt.timestep * substeps_; }
int MujocoRobot::nq() const { return static_cast<int>(model_->nq); }
int MujocoRobot::nv() const { return static_cast<int>(model_->nv); }
double MujocoRobot::totalMass() const { return model_->body_subtreemass[root_body_]; }

VecX MujocoRobot::actuatorJointInertia() const {
  const int nv = model_->nv;
  std::vector<mjtNum> full(static_cast<std::size_t>(nv) * static_cast<std::size_t>(nv));
  mj_fullM(model_, data_, full.data());
  VecX out(nu_);
  for (int i = 0; i < nu_; ++i) out[i] = full[static_cast<std::size_t>(act_dof_adr_[i]) * (nv + 1)];
  return out;
}
double MujocoRobot::soleMass() const {
  return model_->body_subtreemass[sole_body_[0]] + model_->body_subtreemass[sole_body_[1]];
}

// ------------------------------------------------------------------ lifecycle
void MujocoRobot::reset(const VecX* qpos) {
  if (qpos && qpos->size() != model_->nq)
    throw std::invalid_argument("MujocoRobot::reset: qpos has size " + std::to_string(qpos->size()) +
                                ", expected nq = " + std::to_string(model_->nq));
  const int stance = mj_name2id(model_, mjOBJ_KEY, "stance");
  if (stance >= 0)
    mj_resetDataKeyframe(model_, data_, stance);
  else
    mj_resetData(model_, data_);
  if (qpos) std::copy(qpos->data(), qpos->data() + qpos->size(), data_->qpos);
  for (Slot& s : ring_) {
    s.torque.setZero();
    s.position.setZero();
    s.velocity.setZero();
    s.kp.setZero();
    s.kd.setZero();
    s.received = false;
  }
  tick_ = 0;
  sequence_ = 0;
  first_command_tick_ = 0;
  counters_ = MujocoRobotCounters{};
  counters_.latency_ticks = options_.latency_ticks;
  counters_.latency_buffer_slots = static_cast<int>(ring_.size());
  rng_.seed(options_.seed);
  normal_.reset();
  mj_forward(model_, data_);  // ctrl = 0: nothing received yet
  sampleTickMean(1.0, true);
}

void MujocoRobot::sampleTickMean(double weight, bool first) {
  const mjtNum* sd = data_->sensordata;
  const auto put = [&](int slot, int adr) {
    for (int k = 0; k < 3; ++k) tick_mean_[slot + k] = (first ? 0.0 : tick_mean_[slot + k]) + weight * sd[adr + k];
  };
  put(0, gyro_adr_);
  put(3, accel_adr_);
  for (int s = 0; s < 2; ++s) {
    put(6 + 6 * s, ft_force_adr_[s]);
    put(9 + 6 * s, ft_torque_adr_[s]);
  }
}

// ------------------------------------------------------------------ per tick
void MujocoRobot::readSensors(SensorFrame& out) {
  if (out.encoder_position.size() != nu_ || out.encoder_velocity.size() != nu_) out.resize(nu_);
  const mjtNum* sd = data_->sensordata;
  out.sequence = ++sequence_;
  out.time = data_->time;
  out.fault_bits = 0;
  const auto noisy = [this](double x, double sigma) { return sigma > 0.0 ? x + sigma * normal_(rng_) : x; };
  for (int k = 0; k < 3; ++k) {
    out.imu.gyro[k] = noisy(tick_mean_[k], options_.gyro_noise);
    out.imu.accel[k] = noisy(tick_mean_[3 + k], options_.accel_noise);
  }
  for (int i = 0; i < nu_; ++i) {
    out.encoder_position[i] = noisy(sd[enc_pos_adr_[i]], options_.encoder_position_noise);
    out.encoder_velocity[i] = noisy(sd[enc_vel_adr_[i]], options_.encoder_velocity_noise);
  }
  // MuJoCo's force/torque sensor on the sole site reports the wrench the sole
  // receives from its parent (the foot). Standing, that is −(ground reaction −
  // sole weight): force.z < 0. The poise convention is the wrench the ground,
  // through the sole, exerts ON the robot above the sensor — the opposite sign
  // (verified by the test "standing: Σ force.z = (m − m_soles)·g").
  for (int s = 0; s < 2; ++s) {
    for (int k = 0; k < 3; ++k) {
      out.foot[s].force[k] = noisy(-tick_mean_[6 + 6 * s + k], options_.ft_force_noise);
      out.foot[s].torque[k] = noisy(-tick_mean_[9 + 6 * s + k], options_.ft_torque_noise);
    }
  }
  ++counters_.sensor_frames;
}

void MujocoRobot::applyCommand(const ActuatorCommand& cmd) {
  const std::size_t slots = ring_.size();
  Slot& w = ring_[tick_ % slots];
  if (counters_.commands++ == 0) first_command_tick_ = tick_;
  const bool sized = cmd.torque.size() == nu_ && cmd.position.size() == nu_ && cmd.velocity.size() == nu_ &&
                     cmd.kp.size() == nu_ && cmd.kd.size() == nu_;
  w.received = true;
  const bool servo = options_.drive == ActuatorDrive::kPosition;
  if (!sized) {  // unusable command: zero torque, no gains, the servos off (a safe, passive robot)
    w.received = !servo;
    w.torque.setZero();
    w.position.setZero();
    w.velocity.setZero();
    w.kp.setZero();
    w.kd.setZero();
    counters_.non_finite_components += static_cast<std::uint64_t>(nu_);
  } else {
    std::uint64_t& bad = counters_.non_finite_components;
    for (int i = 0; i < nu_; ++i) {
      w.torque[i] = sanitize(cmd.torque[i], bad);
      w.position[i] = servo && !std::isfinite(cmd.position[i]) ? (++bad, data_->qpos[act_qpos_adr_[i]])
                                                               : sanitize(cmd.position[i], bad);
      w.velocity[i] = sanitize(cmd.velocity[i], bad);
      w.kp[i] = sanitize(cmd.kp[i], bad);
      w.kd[i] = sanitize(cmd.kd[i], bad);
    }
  }
  computeControl();
}

void MujocoRobot::computeControl() {
  // due at tick k: the command written at tick k − L, i.e. slot (k − L) mod (L + 1) = (k + 1) mod (L + 1)
  const std::size_t slots = ring_.size();
  const Slot& s = ring_[(tick_ + 1) % slots];
  const mjtNum* qpos = data_->qpos;
  const mjtNum* qvel = data_->qvel;
  const bool servo = options_.drive == ActuatorDrive::kPosition;
  for (int i = 0; i < nu_; ++i) {
    double tau = 0.0;
    if (servo) {
      if (s.received)
        tau = options_.servo_kp[i] * (s.position[i] - qpos[act_qpos_adr_[i]]) +
              options_.servo_kd[i] * (s.velocity[i] - qvel[act_dof_adr_[i]]);
    } else {
      tau = s.torque[i];
      if (s.kp[i] != 0.0) tau += s.kp[i] * (s.position[i] - qpos[act_qpos_adr_[i]]);
      if (s.kd[i] != 0.0) tau += s.kd[i] * (s.velocity[i] - qvel[act_dof_adr_[i]]);
    }
    if (!std::isfinite(tau)) {  // e.g. huge gains × huge errors: never NaN to a motor
      tau = 0.0;
      ++counters_.non_finite_components;
    }
    if (tau < ctrl_lo_[i]) {
      tau = ctrl_lo_[i];
      ++counters_.clamped_components;
    } else if (tau > ctrl_hi_[i]) {
      tau = ctrl_hi_[i];
      ++counters_.clamped_components;
    }
    data_->ctrl[i] = tau;
  }
}

void MujocoRobot::step(int n) {
  const std::size_t slots = ring_.size();
  for (int k = 0; k < n; ++k) {
    for (int sub = 0; sub < substeps_; ++sub) {
      computeControl();  // PD on the current state, command due at this tick
      mj_step2(model_, data_);  // actuation, acceleration, constraints, acc/force sensors, integrate
      mj_step1(model_, data_);  // new state: kinematics, pos/vel sensors
      sampleTickMean(1.0 / substeps_, sub == 0);
    }
    ++tick_;
    ++counters_.steps;
    if (slots > 1) {  // zero-order hold: the new tick's slot starts as the latest command
      const Slot& last = ring_[(tick_ - 1) % slots];
      Slot& next = ring_[tick_ % slots];
      next.torque = last.torque;
      next.position = last.position;
      next.velocity = last.velocity;
      next.kp = last.kp;
      next.kd = last.kd;
      next.received = last.received;
    }
  }
  if (n > 0) computeControl();  // appliedControl() = what the next tick applies if no command comes
}

void MujocoRobot::applyExternalForce(int body_id, const Vec3& force_world, const Vec3& torque_world) {
  if (body_id < 0 || body_id >= model_->nbody) return;
  mjtNum* x = data_->xfrc_applied + 6 * body_id;
  for (int k = 0; k < 3; ++k) {
    x[k] = std::isfinite(force_world[k]) ? force_world[k] : 0.0;
    x[3 + k] = std::isfinite(torque_world[k]) ? torque_world[k] : 0.0;
  }
}

void MujocoRobot::applyExternalForce(const std::string& body, const Vec3& force_world, const Vec3& torque_world) {
  applyExternalForce(bodyId(body), force_world, torque_world);
}

double MujocoRobot::runOpenLoop(int ticks, const ActuatorCommand& command) {
  SensorFrame frame;
  frame.resize(nu_);
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < ticks; ++k) {
    readSensors(frame);
    applyCommand(command);
    step(1);
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

MujocoRobotCounters MujocoRobot::counters() const {
  MujocoRobotCounters c = counters_;
  if (c.commands > 0) {
    const std::uint64_t held = tick_ - first_command_tick_ + 1;  // slots written since the first command
    c.latency_buffer_filled = static_cast<int>(std::min<std::uint64_t>(held, ring_.size()));
    c.command_due = held > static_cast<std::uint64_t>(options_.latency_ticks);
  }
  return c;
}

// ------------------------------------------------------------------ ground truth
double MujocoRobot::time() const { return data_->time; }

Vec3 MujocoRobot::basePosition() const { return Eigen::Map<const Vec3>(data_->xpos + 3 * root_body_); }

Eigen::Vector4d MujocoRobot::baseQuaternion() const {
  return Eigen::Map<const Eigen::Vector4d>(data_->xquat + 4 * root_body_);
}

Mat3 MujocoRobot::baseRotation() const {
  // xmat is row-major
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(data_->xmat + 9 * root_body_);
}

Vec3 MujocoRobot::baseLinearVelocity() const {
  mjtNum v[6];
  mj_objectVelocity(model_, data_, mjOBJ_BODY, root_body_, v, 0);
  return Vec3(v[3], v[4], v[5]);
}

Vec3 MujocoRobot::baseAngularVelocityWorld() const {
  mjtNum v[6];
  mj_objectVelocity(model_, data_, mjOBJ_BODY, root_body_, v, 0);
  return Vec3(v[0], v[1], v[2]);
}

Vec3 MujocoRobot::baseAngularVelocityBody() const { return baseRotation().transpose() * baseAngularVelocityWorld(); }

Vec3 MujocoRobot::comPosition() const { return Eigen::Map<const Vec3>(data_->subtree_com + 3 * root_body_); }

Vec3 MujocoRobot::comVelocity() {
  mj_subtreeVel(model_, data_);
  return Eigen::Map<const Vec3>(data_->subtree_linvel + 3 * root_body_);
}

Eigen::Map<const VecX> MujocoRobot::qpos() const { return Eigen::Map<const VecX>(data_->qpos, model_->nq); }
Eigen::Map<const VecX> MujocoRobot::qvel() const { return Eigen::Map<const VecX>(data_->qvel, model_->nv); }
Eigen::Map<const VecX> MujocoRobot::appliedControl() const { return Eigen::Map<const VecX>(data_->ctrl, nu_); }

void MujocoRobot::setState(const VecX& qpos, const VecX& qvel) {
  if (qpos.size() != model_->nq || qvel.size() != model_->nv)
    throw std::invalid_argument("MujocoRobot::setState: sizes (" + std::to_string(qpos.size()) + ", " +
                                std::to_string(qvel.size()) + "), expected (nq, nv) = (" +
                                std::to_string(model_->nq) + ", " + std::to_string(model_->nv) + ")");
  std::copy(qpos.data(), qpos.data() + qpos.size(), data_->qpos);
  std::copy(qvel.data(), qvel.data() + qvel.size(), data_->qvel);
  computeControl();
  mj_forward(model_, data_);
  sampleTickMean(1.0, true);
}

Vec2 MujocoRobot::ankleAngles(int side) const {
  const int s = side == 0 ? 0 : 1;
  return Vec2(data_->qpos[ankle_roll_qadr_[s]], data_->qpos[ankle_pitch_qadr_[s]]);
}

Vec3 MujocoRobot::solePosition(int side) const {
  return Eigen::Map<const Vec3>(data_->xpos + 3 * sole_body_[side == 0 ? 0 : 1]);
}

ContactSummary MujocoRobot::contacts() const {
  ContactSummary c;
  c.num_contacts = data_->ncon;
  for (int i = 0; i < data_->ncon; ++i) {
    const mjContact& con = data_->contact[i];
    const int g0 = con.geom[0], g1 = con.geom[1];
    if (g0 != floor_geom_ && g1 != floor_geom_) continue;
    ++c.num_floor_contacts;
    const int other = g0 == floor_geom_ ? g1 : g0;
    if (other == sole_geom_[0]) {
      c.left_sole_on_floor = true;
    } else if (other == sole_geom_[1]) {
      c.right_sole_on_floor = true;
    } else if (!c.non_foot_floor_contact) {
      c.non_foot_floor_contact = true;
      c.first_non_foot_geom = other;
    }
  }
  return c;
}

}  // namespace poise::sim
