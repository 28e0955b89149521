#include "poise/rt/rt_loop.hpp"

#include "poise/rt/realtime_thread.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace poise {
namespace rt {

const char* to_string(RtState s) noexcept {
  switch (s) {
    case RtState::kEnabling: return "enabling";
    case RtState::kCalibrating: return "calibrating";
    case RtState::kStandingUp: return "standing_up";
    case RtState::kStandHold: return "stand_hold";
    case RtState::kBalancing: return "balancing";
    case RtState::kDamping: return "damping";
    case RtState::kDisabled: return "disabled";
    case RtState::kWalking: return "walking";
  }
  return "unknown";
}

namespace rt_fault {
const char* name(int bit) noexcept {
  static constexpr const char* kNames[kCount] = {"watchdog",           "motor_fault", "sensor_fault",   "encoder_range",
                                                 "controller_fallback", "tilt",        "enable_timeout", "activate_failed"};
  return bit >= 0 && bit < kCount ? kNames[bit] : "unknown";
}
}  // namespace rt_fault

namespace {

std::int64_t steadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Bits of the devices the bus reports on (actuators 0..n−1, sensors 24–26).
std::uint32_t expectedDevices(const BusSection& b, int n) {
  const bool imu = b.kind == BusKind::kCanMit ? b.can.imu : b.ethercat.imu;
  const bool ft = b.kind == BusKind::kCanMit ? b.can.foot_ft : b.ethercat.foot_ft;
  std::uint32_t bits = n >= 32 ? 0xFFFFFFFFu : ((1u << n) - 1u);
  if (imu) bits |= bus::fault_bits::kImu;
  if (ft) bits |= bus::fault_bits::kLeftFoot | bus::fault_bits::kRightFoot;
  return bits;
}

constexpr int kFixedColumns = 61;  // columns before the per-actuator ones (see logColumns)

}  // namespace

std::vector<RtLoop::LogColumn> RtLoop::logColumnInfo(const RtConfig& config) {
  // The record's fixed part, in the order tick() writes it (v[0..kFixedColumns)).
  std::vector<LogColumn> c = {
      {"t", "s", "time", "time since the loop started (tick × period)"},
      {"state", "", "status", "RtState code (poise.rt.STATES)"},
      {"faults", "", "status", "latched fault bits (poise.rt.FAULTS)"},
      {"read_status", "", "status", "the bus read's status code"},
      {"write_status", "", "status", "the bus write's status code"},
      {"controller_status", "", "status", "ControllerStatus code"},
      {"wbc_status", "", "status", "WbcStatus code (−1 while not balancing or walking)"},
      {"qp_iterations", "", "status", "the WBC QP's iterations this tick"},
      {"compute_us", "µs", "timing", "the tick's own work, from the frame's arrival to the command being ready"},
      {"wake_us", "µs", "timing", "the clock's wake-up latency (0 when bus-paced)"},
      {"missing_bits", "", "status", "devices missing from this tick's frame (bit i: actuator i; 24–26: IMU, feet)"},
      {"fault_bits", "", "status", "devices reporting a fault in this frame (same bits)"},
      {"bus_lost", "", "bus", "bus counter: frames lost (cumulative)"},
      {"bus_malformed", "", "bus", "bus counter: malformed frames (cumulative)"},
      {"bus_stale", "", "bus", "bus counter: stale frames (cumulative)"},
      {"bus_actuator_missing", "", "bus", "bus counter: actuator replies missing (cumulative)"},
      {"bus_sensor_missing", "", "bus", "bus counter: sensor replies missing (cumulative)"},
      {"bus_nan_commands", "", "bus", "bus counter: non-finite commands replaced (cumulative)"},
      {"bus_clamped_commands", "", "bus", "bus counter: commands clamped to their limits (cumulative)"},
      {"bus_wrong_wkc", "", "bus", "bus counter: EtherCAT working-counter mismatches (cumulative)"},
      {"bus_duplicate", "", "bus", "bus counter: duplicate frames (cumulative)"},
      {"base_x", "m", "estimate", "estimated base position x, world (0 while not balancing)"},
      {"base_y", "m", "estimate", "estimated base position y, world"},
      {"base_z", "m", "estimate", "estimated base position z, world"},
      {"base_qx", "", "estimate", "estimated base orientation, world←base quaternion x"},
      {"base_qy", "", "estimate", "estimated base orientation, quaternion y"},
      {"base_qz", "", "estimate", "estimated base orientation, quaternion z"},
      {"base_qw", "", "estimate", "estimated base orientation, quaternion w"},
      {"com_x", "m", "estimate", "estimated centre of mass x, world"},
      {"com_y", "m", "estimate", "estimated centre of mass y, world"},
      {"com_z", "m", "estimate", "estimated centre of mass z, world"},
      {"tilt", "rad", "estimate", "estimated base tilt from the vertical"},
      {"read_wait_us", "µs", "timing", "the bus read's wait, before compute_us"},
      {"gyro_x", "rad/s", "imu", "IMU angular velocity x, IMU frame"},
      {"gyro_y", "rad/s", "imu", "IMU angular velocity y, IMU frame"},
      {"gyro_z", "rad/s", "imu", "IMU angular velocity z, IMU frame"},
      {"accel_x", "m/s²", "imu", "IMU specific force x, IMU frame"},
      {"accel_y", "m/s²", "imu", "IMU specific force y, IMU frame"},
      {"accel_z", "m/s²", "imu", "IMU specific force z, IMU frame"}};
  for (const char* side : {"left", "right"}) {
    const std::string foot = std::string(side) + " foot F/T ";
    for (const char* a : {"x", "y", "z"})
      c.push_back({std::string("ft_") + side + "_f" + a, "N", "ft", foot + "force " + a + ", sensor frame"});
    for (const char* a : {"x", "y", "z"})
      c.push_back({std::string("ft_") + side + "_t" + a, "N·m", "ft", foot + "torque " + a + ", sensor frame"});
  }
  const std::vector<LogColumn> walking = {
      {"gait_phase", "", "walking", "GaitPhase code (−1 without walking)"},
      {"step_index", "", "walking", "the gait's step index"},
      {"zmp_ref_x", "m", "walking", "the plan's ZMP x, world"},
      {"zmp_ref_y", "m", "walking", "the plan's ZMP y, world"},
      {"zmp_meas_x", "m", "walking", "the measured ZMP x, world"},
      {"zmp_meas_y", "m", "walking", "the measured ZMP y, world"},
      {"plan_age", "s", "walking", "the age of the MPC plan in use"},
      {"controller_us", "µs", "timing", "BalanceController::update (part of compute_us)"},
      {"write_us", "µs", "timing", "the bus write, after compute_us"},
      {"wbc_limit_violation", "", "status",
       "wbc.solver jerk: the largest excess of a limit row over its bound (N, N·m or rad/s²); 0 with the QP"}};
  c.insert(c.end(), walking.begin(), walking.end());
  if (c.size() != static_cast<std::size_t>(kFixedColumns))
    throw std::logic_error("RtLoop::logColumnInfo: the fixed columns do not match the record tick() writes");
  for (const auto& a : config.robot.actuator_names) {
    c.push_back({"pos_" + a, "rad", "actuators", a + ": encoder position (a joint's, or a parallel ankle's crank)"});
    c.push_back({"vel_" + a, "rad/s", "actuators", a + ": encoder velocity"});
    c.push_back({"tau_" + a, "N·m", "actuators", a + ": commanded motor torque"});
    c.push_back({"qdes_" + a, "rad", "actuators", a + ": commanded position (NaN when its kp is 0)"});
  }
  return c;
}

std::vector<std::string> RtLoop::logColumns(const RtConfig& config) {
  std::vector<std::string> names;
  for (const auto& c : logColumnInfo(config)) names.push_back(c.name);
  return names;
}

RtLoop::RtLoop(const RtConfig& config, const RobotModel& model, bus::ActuatorBus& bus, LogRing* ring)
    : config_(config), bus_(bus), ring_(ring), compute_(1000, 20'000'000), wake_(1000, 20'000'000),
      controller_time_(1000, 20'000'000), write_time_(1000, 20'000'000), read_time_(1000, 20'000'000) {
  n_ = static_cast<int>(config_.robot.actuator_names.size());
  if (bus_.numActuators() != n_)
    throw std::invalid_argument("RtLoop: the bus has " + std::to_string(bus_.numActuators()) +
                                " actuators, robot.actuator_names " + std::to_string(n_));
  if (ring_ && ring_->numColumns() != static_cast<int>(logColumns(config_).size()) + 1)
    throw std::invalid_argument("RtLoop: the log ring's columns do not match RtLoop::logColumns()");
  controller_ = std::make_unique<BalanceController>(model, config_.controller);
  expected_devices_ = expectedDevices(config_.bus, n_);
  timeout_ticks_ = std::max<std::int64_t>(1, std::llround(config_.safety.watchdog_timeout / config_.loop.period));
  device_timeout_ticks_ = std::max<std::int64_t>(1, std::llround(config_.safety.device_timeout / config_.loop.period));

  // Valid encoder ranges: joints from the URDF, cranks from the ankle geometry.
  q_lo_.resize(n_);
  q_hi_.resize(n_);
  q_stand_.setZero(n_);
  const double margin = config_.safety.encoder_range_margin;
  for (int i = 0; i < n_; ++i) {
    const std::string& a = config_.robot.actuator_names[static_cast<std::size_t>(i)];
    const auto crank = a.find("_ankle_crank_");
    if (crank != std::string::npos) {
      const int side = a.rfind("left", 0) == 0 ? 0 : 1;
      q_lo_[i] = config_.robot.ankle_geometry[static_cast<std::size_t>(side)].crank_min - margin;
      q_hi_[i] = config_.robot.ankle_geometry[static_cast<std::size_t>(side)].crank_max + margin;
    } else {
      const int j = model.jointIndex(a);
      q_lo_[i] = model.jointLowerLimits()[j] - margin;
      q_hi_[i] = model.jointUpperLimits()[j] + margin;
    }
    const auto it = config_.loop.stand_pose.find(a);
    if (it != config_.loop.stand_pose.end()) q_stand_[i] = it->second;
  }
  q_start_.setZero(n_);
  q_des_.setZero(n_);
  v_des_.setZero(n_);
  frame_.resize(n_);
  cmd_.resize(n_);
  dampingCommand();

  if (config_.walking.enabled) {
    const WalkingSection& w = config_.walking;
    const Eigen::Index posture = model.nv() - 6;  // WbcReferences::q_posture: the actuated joints
    for (const auto& [field, v] : {std::pair<const char*, const VecX*>{"posture_offset_walking", &w.reference.posture_offset_walking},
                                   {"arm_swing", &w.reference.arm_swing}})
      if (v->size() != 0 && v->size() != posture)
        throw std::invalid_argument(config_.source_path + ": walking.reference." + field + " has " +
                                    std::to_string(v->size()) + " entries: expected " + std::to_string(posture) +
                                    " (one per joint of the control model) or none");
    mailbox_ = std::make_unique<PlanMailbox>(w.mpc.horizon_steps);
    walking_ = std::make_unique<WalkingReference>(w.reference, *mailbox_);
    walking_->setCommandLimits(MpcScheduler::limitsFor(w.scheduler, w.mpc));  // the scheduler's own
    controller_->setReferenceSource(walking_.get());
  }
}

void RtLoop::applyGaitCommand() noexcept {
  if (!walking_ || !gait_commands_.fetch()) return;
  const GaitCommand& c = gait_commands_.value();
  if (c.kind == GaitCommand::Kind::kStart) {
    if (stopping_) {  // shutting down: a start (or the cancel of a stop) is never obeyed
      ++counters_.starts_refused;
      return;
    }
    const bool walking = state_ == RtState::kWalking;
    // a start from standing needs the balance settled; while walking it cancels a pending stop
    if (!walking && !(state_ == RtState::kBalancing && time_ - state_time_ >= config_.walking.min_balancing)) {
      ++counters_.starts_refused;
      return;
    }
    ++counters_.gait_starts;
  } else if (c.kind == GaitCommand::Kind::kStop) {
    ++counters_.gait_stops;
  }
  poise::applyGaitCommand(c, *walking_);
}

void RtLoop::superviseWalking() noexcept {
  if (!walking_) return;
  const GaitPhase phase = walking_->gait().phase;
  if (state_ == RtState::kBalancing && phase != GaitPhase::kStanding) {
    enter(RtState::kWalking);
    ++counters_.walks;
    counters_.last_walk_start = time_;
    counters_.last_walk_start_monotonic_ns = monotonicNs();
  } else if (state_ == RtState::kWalking && phase == GaitPhase::kStanding) {
    enter(RtState::kBalancing);
    ++counters_.walks_ended;
    counters_.last_walk_end = time_;
    counters_.last_walk_end_monotonic_ns = monotonicNs();
    plan_timed_out_ = false;
  }
  // The plan in use: the tick keeps following the last valid one; a plan wanted
  // but older than max_plan_age (the MPC thread late or gone) stops the walk.
  const PlanMessage& m = mailbox_->latest();
  if (m.sequence != plan_sequence_) {
    plan_sequence_ = m.sequence;
    plan_time_ = time_;
    ++counters_.plans_fetched;
  }
  const MpcRequest& r = walking_->mpcRequest();
  if (!r.valid) {
    wanted_since_ = -1.0;
  } else {
    if (wanted_since_ < 0.0) wanted_since_ = time_;
    // the age of the plan in use (t − its state's stamp), or how long the first one is overdue
    const double age = plan_time_ >= wanted_since_ ? walking_->telemetry().plan_age : time_ - wanted_since_;
    counters_.max_plan_age = std::max(counters_.max_plan_age, age);
    if (age > config_.walking.max_plan_age && !plan_timed_out_) {
      plan_timed_out_ = true;
      ++counters_.plan_timeouts;
      walking_->requestStop();
    }
  }
  TickSnapshot s;
  s.gait = gaitSnapshot(*walking_);
  s.t = time_;
  s.monotonic_ns = monotonicNs();
  s.state = state_;
  s.start_allowed = state_ == RtState::kBalancing && time_ - state_time_ >= config_.walking.min_balancing && !stopping_;
  s.shutdown = shutdown_walk_;
  snapshots_.publish(s);
}

void RtLoop::enter(RtState s) noexcept {
  state_ = s;
  state_tick_ = tick_;
  state_time_ = time_;
  auto& first = counters_.state_entry_tick[static_cast<std::size_t>(s)];
  if (first == 0) {
    first = tick_ + 1;
    counters_.state_entry_monotonic_ns[static_cast<std::size_t>(s)] = monotonicNs();
  }
}

void RtLoop::raise(std::uint32_t fault) noexcept {
  for (int b = 0; b < rt_fault::kCount; ++b)
    if ((fault & (1u << b)) && counters_.fault_tick[static_cast<std::size_t>(b)] == 0)
      counters_.fault_tick[static_cast<std::size_t>(b)] = tick_ + 1;
  faults_ |= fault;
  if (state_ != RtState::kDamping && state_ != RtState::kDisabled) enter(RtState::kDamping);
}

void RtLoop::dampingCommand() noexcept {
  cmd_.torque.setZero();
  cmd_.position = frame_.encoder_position;
  cmd_.velocity.setZero();
  cmd_.kp.setZero();
  cmd_.kd.setConstant(config_.controller.damping_kd);
  // a non-finite encoder must not leak into the command's position
  for (int i = 0; i < n_; ++i)
    if (!std::isfinite(cmd_.position[i])) cmd_.position[i] = 0.0;
}

void RtLoop::poseCommand(const VecX& q_des, const VecX& v_des, double kp, double kd) noexcept {
  cmd_.torque.setZero();
  cmd_.position = q_des;
  cmd_.velocity = v_des;
  cmd_.kp.setConstant(kp);
  cmd_.kd.setConstant(kd);
}

bool RtLoop::encodersValid() const noexcept {
  for (int i = 0; i < n_; ++i) {
    const double q = frame_.encoder_position[i];
    if (!std::isfinite(q) || !std::isfinite(frame_.encoder_velocity[i]) || q < q_lo_[i] || q > q_hi_[i]) return false;
  }
  return true;
}

void RtLoop::watchdog(bus::BusReadStatus status) noexcept {
  const std::uint32_t expected = expected_devices_;
  const std::uint32_t missing = status == bus::BusReadStatus::kNoData ? expected : (bus_.lastMissing() & expected);
  if (missing != expected) last_any_ = tick_;
  heard_ |= expected & ~missing;
  const bool armed = watchdog_armed_;
  if (armed && static_cast<std::int64_t>(tick_ - last_any_) >= timeout_ticks_) raise(rt_fault::kWatchdog);
  for (int b = 0; b < 32; ++b) {
    if (!(expected & (1u << b))) continue;
    if (!(missing & (1u << b))) {
      last_seen_[static_cast<std::size_t>(b)] = tick_;
    } else if (armed && static_cast<std::int64_t>(tick_ - last_seen_[static_cast<std::size_t>(b)]) >= device_timeout_ticks_) {
      raise(rt_fault::kWatchdog);
    }
  }
}

void RtLoop::checkFrame() noexcept {
  std::uint32_t seen = 0;
  if (frame_.fault_bits & bus::fault_bits::kActuatorMask) seen |= rt_fault::kMotorFault;
  if (frame_.fault_bits & (bus::fault_bits::kImu | bus::fault_bits::kLeftFoot | bus::fault_bits::kRightFoot))
    seen |= rt_fault::kSensorFault;
  if (!frame_.imu.gyro.allFinite() || !frame_.imu.accel.allFinite()) seen |= rt_fault::kSensorFault;
  for (const auto& f : frame_.foot)
    if (!f.force.allFinite() || !f.torque.allFinite()) seen |= rt_fault::kSensorFault;
  if (!encodersValid()) seen |= rt_fault::kEncoderRange;
  fault_run_ = seen ? fault_run_ + 1 : 0;
  if (seen && fault_run_ >= config_.safety.fault_ticks_to_damping) raise(seen);
}

double RtLoop::estimatedTilt() const noexcept {
  const VecX& q = controller_->telemetry().q;
  if (q.size() < 7) return 0.0;
  const Eigen::Quaterniond quat(q[6], q[3], q[4], q[5]);
  return std::acos(std::clamp(quat.normalized().toRotationMatrix()(2, 2), -1.0, 1.0));
}

void RtLoop::tick(std::uint64_t tick, std::int64_t wake_latency_ns) noexcept {
  const std::int64_t t_start = steadyNs();
  tick_ = tick;
  time_ = static_cast<double>(tick) * config_.loop.period;
  ++counters_.ticks;

  const bus::BusReadStatus rs = bus_.read(frame_);
  const std::int64_t t0 = steadyNs();  // compute time: from the frame's arrival to the command being ready
  controller_ns_ = write_ns_ = 0;
  const std::int64_t read_wait_ns = t0 - t_start;
  if (rs == bus::BusReadStatus::kOk) ++counters_.frames_ok;
  else if (rs == bus::BusReadStatus::kPartial) ++counters_.frames_partial;
  else ++counters_.frames_none;

  if (!stopping_ && (stop_requested_.load(std::memory_order_relaxed) ||
                     (config_.loop.duration > 0.0 && time_ >= config_.loop.duration))) {
    stopping_ = true;
    if (state_ == RtState::kWalking && config_.loop.walk_stop_timeout > 0.0) {
      shutdown_walk_ = true;  // the MPC thread stops the walk (snapshot.shutdown); damping once it stands
      shutdown_since_ = time_;
    } else if (state_ == RtState::kDamping) {
      state_time_ = time_;  // damping_time counts from the stop
    } else if (state_ != RtState::kDisabled) {
      enter(RtState::kDamping);
    }
  }
  if (shutdown_walk_) {
    if (state_ != RtState::kWalking) {  // the walk ended into balancing (or a fault damped it)
      shutdown_walk_ = false;
      if (state_ == RtState::kBalancing) {
        ++counters_.shutdown_walk_stops;
        enter(RtState::kDamping);
      } else if (state_ == RtState::kDamping) {
        state_time_ = time_;
      }
    } else if (time_ - shutdown_since_ >= config_.loop.walk_stop_timeout - 0.5 * config_.loop.period) {
      shutdown_walk_ = false;
      ++counters_.shutdown_walk_timeouts;
      enter(RtState::kDamping);
    }
  }

  if (state_ != RtState::kDisabled) watchdog(rs);  // records who answered; trips once armed
  if (watchdog_armed_ && state_ != RtState::kDamping && state_ != RtState::kDisabled) checkFrame();

  ControllerStatus cs = ControllerStatus::kNotActive;
  const double in_state = time_ - state_time_;
  switch (state_) {
    case RtState::kEnabling:
      dampingCommand();
      // every device heard at least once (not necessarily in one read: with
      // random frame loss a complete read is rare) and enabled
      if (heard_ == expected_devices_ && bus_.devicesEnabled()) {
        enter(RtState::kCalibrating);
        for (auto& s : last_seen_) s = tick_;
        last_any_ = tick_;
        watchdog_armed_ = true;  // from here on, every device must keep answering
        q_start_ = frame_.encoder_position;
      } else if (in_state >= config_.loop.enable_timeout) {
        raise(rt_fault::kEnableTimeout);
      }
      break;
    case RtState::kCalibrating:
      poseCommand(q_start_, v_des_.setZero(), config_.loop.stand_kp, config_.loop.stand_kd);
      if (in_state >= config_.loop.calibrate) {
        q_start_ = frame_.encoder_position;
        enter(RtState::kStandingUp);
      }
      break;
    case RtState::kStandingUp: {
      const double T = config_.loop.stand_up;
      const double tau = T > 0.0 ? std::clamp(in_state / T, 0.0, 1.0) : 1.0;
      // quintic smoothstep: zero velocity and acceleration at both ends
      const double s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
      const double ds = T > 0.0 ? 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / T : 0.0;
      q_des_ = q_start_ + s * (q_stand_ - q_start_);
      v_des_ = ds * (q_stand_ - q_start_);
      poseCommand(q_des_, v_des_, config_.loop.stand_kp, config_.loop.stand_kd);
      if (tau >= 1.0) enter(RtState::kStandHold);
      break;
    }
    case RtState::kStandHold:
      poseCommand(q_stand_, v_des_.setZero(), config_.loop.stand_kp, config_.loop.stand_kd);
      if (in_state >= config_.loop.stand_hold) {
        if (controller_->activate(frame_)) {
          enter(RtState::kBalancing);
        } else {
          raise(rt_fault::kActivateFailed);
        }
      }
      break;
    case RtState::kBalancing:
    case RtState::kWalking: {
      ++counters_.controller_ticks;
      if (state_ == RtState::kWalking) ++counters_.walking_ticks;
      applyGaitCommand();
      const std::int64_t c0 = steadyNs();
      cs = controller_->update(frame_, cmd_);
      controller_ns_ = steadyNs() - c0;
      if (cs != ControllerStatus::kOk) {
        ++counters_.controller_fallbacks;
        if (++fallback_run_ >= config_.safety.fallback_ticks_to_damping) raise(rt_fault::kControllerFallback);
      } else {
        fallback_run_ = 0;
      }
      tilt_ = estimatedTilt();
      if (!(tilt_ <= config_.safety.max_base_tilt)) raise(rt_fault::kTilt);
      if (state_ != RtState::kDamping) superviseWalking();
      break;
    }
    case RtState::kDamping:
    case RtState::kDisabled:
      break;
  }
  if (state_ == RtState::kDamping) {
    if (walking_ && state_tick_ == tick_) {  // the MPC thread learns at once that the walk is over
      TickSnapshot s;
      s.gait = gaitSnapshot(*walking_);  // moving: the walk was cut (a fault); standing: it had ended
      s.t = time_;
      s.monotonic_ns = monotonicNs();
      s.state = state_;
      snapshots_.publish(s);
    }
    dampingCommand();
    ++counters_.damping_ticks;
    if (stopping_ && time_ - state_time_ >= config_.loop.damping_time) enter(RtState::kDisabled);
  }

  // The bus I/O (the read's wait before, the write after) is timed apart: its
  // cost is the transport's (system calls, the peer's pace), not the tick's.
  const std::int64_t compute_ns = steadyNs() - t0;
  bus::BusWriteStatus ws = bus::BusWriteStatus::kOk;
  if (state_ != RtState::kDisabled) {
    const std::int64_t w0 = steadyNs();
    ws = bus_.write(cmd_);
    write_ns_ = steadyNs() - w0;
    if (ws == bus::BusWriteStatus::kSanitized) ++counters_.commands_fixed;
    else if (ws != bus::BusWriteStatus::kOk) ++counters_.write_failures;
  }
  compute_.add(compute_ns);
  if (controller_ns_ > 0) controller_time_.add(controller_ns_);
  write_time_.add(write_ns_);
  read_time_.add(read_wait_ns);
  if (config_.loop.clock == LoopClock::kRealtime) wake_.add(wake_latency_ns);
  log(rs, ws, cs, compute_ns, wake_latency_ns, read_wait_ns);
}

void RtLoop::log(bus::BusReadStatus rs, bus::BusWriteStatus ws, ControllerStatus cs, std::int64_t compute_ns,
                 std::int64_t wake_ns, std::int64_t read_wait_ns) noexcept {
  if (!ring_) return;
  double* r = ring_->reserve();
  if (r) {
    const auto& bc = bus_.counters();
    const auto& tel = controller_->telemetry();
    double* v = r + 1;
    v[0] = time_;
    v[1] = static_cast<double>(state_);
    v[2] = static_cast<double>(faults_);
    v[3] = static_cast<double>(rs);
    v[4] = static_cast<double>(ws);
    v[5] = static_cast<double>(cs);
    const bool controlled = state_ == RtState::kBalancing || state_ == RtState::kWalking;
    v[6] = controlled ? static_cast<double>(tel.wbc_status) : -1.0;
    v[7] = tel.qp_iterations;
    v[8] = 1e-3 * static_cast<double>(compute_ns);
    v[9] = 1e-3 * static_cast<double>(wake_ns);
    v[10] = static_cast<double>(bus_.lastMissing());
    v[11] = static_cast<double>(frame_.fault_bits);
    v[12] = static_cast<double>(bc.lost);
    v[13] = static_cast<double>(bc.malformed);
    v[14] = static_cast<double>(bc.stale);
    v[15] = static_cast<double>(bc.actuator_missing);
    v[16] = static_cast<double>(bc.sensor_missing);
    v[17] = static_cast<double>(bc.nan_commands);
    v[18] = static_cast<double>(bc.clamped_commands);
    v[19] = static_cast<double>(bc.wrong_wkc);
    v[20] = static_cast<double>(bc.duplicate);
    const bool est = tel.q.size() >= 7 && controller_->active();
    for (int k = 0; k < 7; ++k) v[21 + k] = est ? tel.q[k] : 0.0;
    for (int k = 0; k < 3; ++k) v[28 + k] = est ? tel.p_com[k] : 0.0;
    v[31] = est ? tilt_ : 0.0;
    v[32] = 1e-3 * static_cast<double>(read_wait_ns);
    for (int k = 0; k < 3; ++k) {
      v[33 + k] = frame_.imu.gyro[k];
      v[36 + k] = frame_.imu.accel[k];
      for (int side = 0; side < 2; ++side) {
        v[39 + 6 * side + k] = frame_.foot[static_cast<std::size_t>(side)].force[k];
        v[42 + 6 * side + k] = frame_.foot[static_cast<std::size_t>(side)].torque[k];
      }
    }
    if (walking_ && controlled) {
      const WalkingTelemetry& wt = walking_->telemetry();
      v[51] = static_cast<double>(walking_->gait().phase);
      v[52] = wt.step_index;
      v[53] = wt.zmp_ref.x();
      v[54] = wt.zmp_ref.y();
      v[55] = wt.zmp_measured.x();
      v[56] = wt.zmp_measured.y();
      v[57] = wt.plan_age;
    } else {
      v[51] = -1.0;
      for (int k = 52; k < 58; ++k) v[k] = 0.0;
    }
    v[58] = 1e-3 * static_cast<double>(controller_ns_);
    v[59] = 1e-3 * static_cast<double>(write_ns_);
    v[60] = controlled ? tel.wbc_limit_violation : 0.0;
    double* a = v + kFixedColumns;
    for (int i = 0; i < n_; ++i, a += 4) {
      a[0] = frame_.encoder_position[i];
      a[1] = frame_.encoder_velocity[i];
      a[2] = cmd_.torque[i];
      a[3] = cmd_.kp[i] > 0.0 ? cmd_.position[i] : std::numeric_limits<double>::quiet_NaN();
    }
  }
  ring_->commit();
}

}  // namespace rt
}  // namespace poise
