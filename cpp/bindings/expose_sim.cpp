// poise._core: the robot I/O contract (poise/common/robot_io.hpp), the
// MuJoCo robot stepped from C++ (poise/sim/mujoco_robot.hpp) and the arrays of
// the closed loop's per-tick log (poise/sim/closed_loop.hpp).
// Thin: numpy ⇄ Eigen, the GIL released in step / run_open_loop. A MujocoRobot
// is not thread-safe: use one instance from one thread at a time.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <mujoco/mujoco.h>

#include <optional>
#include <string>
#include <utility>

#include "poise/common/robot_io.hpp"
#include "poise/sim/closed_loop.hpp"
#include "poise/sim/mujoco_robot.hpp"

namespace py = pybind11;

namespace poise::bindings {
namespace {

using poise::sim::ContactSummary;
using poise::sim::MujocoRobot;
using poise::sim::MujocoRobotCounters;
using poise::sim::MujocoRobotOptions;

using Mat23 = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;

// A VecX member set from Python keeps the size it was given; ActuatorCommand
// fields must all have the same size (checked by MujocoRobot.apply_command).
template <class C>
void vecProperty(py::class_<C>& cls, const char* name, VecX C::*member, const char* doc) {
  cls.def_property(
      name, [member](const C& c) { return c.*member; },
      [member](C& c, const VecX& v) { c.*member = v; }, doc);
}

Mat23 stackForce(const SensorFrame& f) {
  Mat23 m;
  m.row(0) = f.foot[0].force.transpose();
  m.row(1) = f.foot[1].force.transpose();
  return m;
}
Mat23 stackTorque(const SensorFrame& f) {
  Mat23 m;
  m.row(0) = f.foot[0].torque.transpose();
  m.row(1) = f.foot[1].torque.transpose();
  return m;
}

int sideIndex(const py::object& side) {
  if (py::isinstance<py::str>(side)) {
    const auto s = side.cast<std::string>();
    if (s == "left") return 0;
    if (s == "right") return 1;
  } else if (py::isinstance<py::int_>(side)) {
    const int i = side.cast<int>();
    if (i == 0 || i == 1) return i;
  }
  throw py::value_error("side must be 'left', 'right', 0 or 1, got " + py::repr(side).cast<std::string>());
}

py::dict contactsDict(const MujocoRobot& r, const ContactSummary& c) {
  py::dict d;
  d["num_contacts"] = c.num_contacts;
  d["num_floor_contacts"] = c.num_floor_contacts;
  d["left_sole_on_floor"] = c.left_sole_on_floor;
  d["right_sole_on_floor"] = c.right_sole_on_floor;
  d["non_foot_floor_contact"] = c.non_foot_floor_contact;
  d["first_non_foot_geom"] = c.first_non_foot_geom;
  py::object geom_name = py::none(), body_name = py::none();
  if (c.first_non_foot_geom >= 0) {
    if (const char* g = mj_id2name(r.model(), mjOBJ_GEOM, c.first_non_foot_geom)) geom_name = py::str(g);
    const int body = r.model()->geom_bodyid[c.first_non_foot_geom];
    if (const char* b = mj_id2name(r.model(), mjOBJ_BODY, body)) body_name = py::str(b);
  }
  d["first_non_foot_geom_name"] = geom_name;  // None if unnamed
  d["first_non_foot_body"] = body_name;
  return d;
}

py::dict countersDict(const MujocoRobotCounters& c) {
  py::dict d;
  d["steps"] = c.steps;
  d["commands"] = c.commands;
  d["non_finite_components"] = c.non_finite_components;
  d["clamped_components"] = c.clamped_components;
  d["sensor_frames"] = c.sensor_frames;
  d["latency_ticks"] = c.latency_ticks;
  d["latency_buffer_slots"] = c.latency_buffer_slots;
  d["latency_buffer_filled"] = c.latency_buffer_filled;
  d["command_due"] = c.command_due;
  return d;
}

// Every ClosedLoopLog column as a numpy array (copies), trimmed to `size`
// ticks (frames: to `num_frames`). The class itself is bound with the
// controller (expose_balance.cpp, registered after this module part): taking
// a py::object keeps this function's signature independent of that order.
py::dict closedLoopLogArrays(const py::object& obj) {
  const auto& log = obj.cast<const ClosedLoopLog&>();
  const Eigen::Index n = log.size, f = log.num_frames;
  py::dict d;
  auto cols = [&](const char* name, const auto& m) { d[name] = MatX(m.leftCols(n)); };
  auto vec = [&](const char* name, const VecX& v) { d[name] = VecX(v.head(n)); };
  vec("time", log.time);
  cols("base_position_true", log.base_position_true);
  cols("base_position_est", log.base_position_est);
  cols("base_velocity_true", log.base_velocity_true);
  cols("base_velocity_est", log.base_velocity_est);
  cols("base_quat_true", log.base_quat_true);
  cols("base_quat_est", log.base_quat_est);
  vec("orientation_error", log.orientation_error);
  cols("com_true", log.com_true);
  cols("com_est", log.com_est);
  cols("com_ref", log.com_ref);
  cols("com_velocity_true", log.com_velocity_true);
  cols("com_velocity_est", log.com_velocity_est);
  cols("com_velocity_ref", log.com_velocity_ref);
  cols("zmp", log.zmp);
  cols("zmp_measured", log.zmp_measured);
  cols("zmp_ref", log.zmp_ref);
  cols("gait", log.gait);
  cols("foot_ref", log.foot_ref);
  cols("foot_est", log.foot_est);
  cols("foot_true", log.foot_true);
  cols("angular_momentum_true", log.angular_momentum_true);
  cols("whole_body_angular_velocity_true", log.whole_body_angular_velocity_true);
  cols("wbc_wrench", log.wbc_wrench);
  cols("momentum", log.momentum);
  cols("torso", log.torso);
  cols("ft_wrench", log.ft_wrench);
  cols("contact", log.contact);
  cols("capture_point", log.capture_point);
  vec("energy", log.energy);
  vec("push_recovery", log.push_recovery);
  cols("foot_tilt", log.foot_tilt);
  cols("recovery_step", log.recovery_step);
  cols("support_base", log.support_base);
  vec("tick_us", log.tick_us);
  for (int i = 0; i < ClosedLoopLog::kStages; ++i)
    d[(std::string("stage_us_") + ClosedLoopLog::kStageNames[i]).c_str()] = VecX(log.stage_us.row(i).head(n).transpose());
  vec("qp_iterations", log.qp_iterations);
  vec("qp_failures", log.qp_failures);
  vec("wbc_limit_violation", log.wbc_limit_violation);
  vec("wbc_status", log.wbc_status);
  vec("status", log.status);
  cols("command", log.command);
  cols("joint_torque", log.joint_torque);
  cols("push_force", log.push_force);
  d["qpos_frames"] = MatX(log.qpos_frames.leftCols(f));
  d["qpos_frame_tick"] = Eigen::VectorXi(log.qpos_frame_tick.head(f));
  d["video_fps"] = log.video_fps;
  return d;
}

}  // namespace

void expose_sim(py::module_& m) {
  // ---- robot I/O contract ------------------------------------------------------
  py::class_<SensorFrame> sf(m, "SensorFrame",
                             "One tick of robot sensors, ACTUATOR space (crank angles). Foot F/T: the wrench the "
                             "ground exerts ON the robot through the sole, sensor (sole) frame; standing, "
                             "foot_force[:, 2] > 0. Rows of foot_force / foot_torque: left, right.");
  sf.def(py::init([](int n) {
           SensorFrame f;
           f.resize(n);
           return f;
         }),
         py::arg("num_actuators") = 0)
      .def_readwrite("sequence", &SensorFrame::sequence)
      .def_readwrite("time", &SensorFrame::time, "[s]")
      .def_readwrite("fault_bits", &SensorFrame::fault_bits)
      .def_property(
          "imu_gyro", [](const SensorFrame& f) { return f.imu.gyro; },
          [](SensorFrame& f, const Vec3& v) { f.imu.gyro = v; }, "[rad/s], IMU frame")
      .def_property(
          "imu_accel", [](const SensorFrame& f) { return f.imu.accel; },
          [](SensorFrame& f, const Vec3& v) { f.imu.accel = v; }, "specific force [m/s²], IMU frame (+9.81 z at rest)")
      .def_property(
          "foot_force", &stackForce,
          [](SensorFrame& f, const Mat23& v) {
            f.foot[0].force = v.row(0).transpose();
            f.foot[1].force = v.row(1).transpose();
          },
          "(2, 3) [N], rows left/right, sensor frame")
      .def_property(
          "foot_torque", &stackTorque,
          [](SensorFrame& f, const Mat23& v) {
            f.foot[0].torque = v.row(0).transpose();
            f.foot[1].torque = v.row(1).transpose();
          },
          "(2, 3) [N·m] about the sensor origin, rows left/right, sensor frame")
      .def("__repr__", [](const SensorFrame& f) {
        return "SensorFrame(sequence=" + std::to_string(f.sequence) + ", time=" + std::to_string(f.time) +
               ", num_actuators=" + std::to_string(f.encoder_position.size()) + ")";
      });
  vecProperty(sf, "encoder_position", &SensorFrame::encoder_position, "[rad], actuator order");
  vecProperty(sf, "encoder_velocity", &SensorFrame::encoder_velocity, "[rad/s], actuator order");

  py::class_<ActuatorCommand> ac(m, "ActuatorCommand",
                                 "Per actuator: τ = torque + kp (position − q) + kd (velocity − v). All five "
                                 "vectors have num_actuators entries (actuator order).");
  ac.def(py::init([](int n) {
           ActuatorCommand c;
           c.resize(n);
           return c;
         }),
         py::arg("num_actuators") = 0)
      .def_readwrite("sequence", &ActuatorCommand::sequence)
      .def("__repr__", [](const ActuatorCommand& c) {
        return "ActuatorCommand(sequence=" + std::to_string(c.sequence) +
               ", num_actuators=" + std::to_string(c.torque.size()) + ")";
      });
  vecProperty(ac, "torque", &ActuatorCommand::torque, "feed-forward [N·m]");
  vecProperty(ac, "position", &ActuatorCommand::position, "[rad] (where kp > 0)");
  vecProperty(ac, "velocity", &ActuatorCommand::velocity, "[rad/s] (where kd > 0)");
  vecProperty(ac, "kp", &ActuatorCommand::kp, "[N·m/rad]");
  vecProperty(ac, "kd", &ActuatorCommand::kd, "[N·m·s/rad]");

  // ---- MuJoCo robot --------------------------------------------------------------
  py::enum_<poise::ActuatorDrive>(m, "ActuatorDrive", "how a simulated drive turns a command into torque")
      .value("torque", poise::ActuatorDrive::kTorque)
      .value("position", poise::ActuatorDrive::kPosition);
  py::class_<MujocoRobotOptions>(m, "MujocoRobotOptions",
                                 "MujocoRobot configuration. timestep 0 keeps the XML's; noise std devs ≥ 0; "
                                 "latency_ticks in [0, 1000]; foot_friction None keeps the XML's.")
      .def(py::init([](std::string xml, double timestep, double gyro_noise, double accel_noise,
                       double encoder_position_noise, double encoder_velocity_noise, double ft_force_noise,
                       double ft_torque_noise, std::uint64_t seed, int latency_ticks,
                       std::optional<double> foot_friction) {
             MujocoRobotOptions o;
             o.xml = std::move(xml);
             o.timestep = timestep;
             o.gyro_noise = gyro_noise;
             o.accel_noise = accel_noise;
             o.encoder_position_noise = encoder_position_noise;
             o.encoder_velocity_noise = encoder_velocity_noise;
             o.ft_force_noise = ft_force_noise;
             o.ft_torque_noise = ft_torque_noise;
             o.seed = seed;
             o.latency_ticks = latency_ticks;
             o.foot_friction = foot_friction;
             return o;
           }),
           py::arg("xml") = std::string(), py::arg("timestep") = 0.0, py::arg("gyro_noise") = 0.0,
           py::arg("accel_noise") = 0.0, py::arg("encoder_position_noise") = 0.0,
           py::arg("encoder_velocity_noise") = 0.0, py::arg("ft_force_noise") = 0.0,
           py::arg("ft_torque_noise") = 0.0, py::arg("seed") = 0, py::arg("latency_ticks") = 0,
           py::arg("foot_friction") = py::none())
      .def_readwrite("xml", &MujocoRobotOptions::xml)
      .def_readwrite("timestep", &MujocoRobotOptions::timestep)
      .def_readwrite("gyro_noise", &MujocoRobotOptions::gyro_noise)
      .def_readwrite("accel_noise", &MujocoRobotOptions::accel_noise)
      .def_readwrite("encoder_position_noise", &MujocoRobotOptions::encoder_position_noise)
      .def_readwrite("encoder_velocity_noise", &MujocoRobotOptions::encoder_velocity_noise)
      .def_readwrite("ft_force_noise", &MujocoRobotOptions::ft_force_noise)
      .def_readwrite("ft_torque_noise", &MujocoRobotOptions::ft_torque_noise)
      .def_readwrite("seed", &MujocoRobotOptions::seed)
      .def_readwrite("latency_ticks", &MujocoRobotOptions::latency_ticks)
      .def_readwrite("foot_friction", &MujocoRobotOptions::foot_friction)
      .def_readwrite("drive", &MujocoRobotOptions::drive, "ActuatorDrive: torque (default) or position (servos)")
      .def_readwrite("servo_kp", &MujocoRobotOptions::servo_kp,
                     "drive = position: each actuator's servo stiffness [N·m/rad] (size num_actuators)")
      .def_readwrite("servo_kd", &MujocoRobotOptions::servo_kd,
                     "drive = position: each actuator's servo damping [N·m·s/rad] (size num_actuators)")
      .def_readwrite("ankle_joints", &MujocoRobotOptions::ankle_joints,
                     "[left roll, left pitch, right roll, right pitch] joint names ('': <side>_ankle_roll / _pitch)")
      .def("validate", &MujocoRobotOptions::validate, "raises ValueError naming the field, value and valid range");

  py::class_<MujocoRobot>(m, "MujocoRobot",
                          "A MuJoCo robot stepped from C++ behind the SensorFrame / ActuatorCommand contract. "
                          "One tick: read_sensors() → controller → apply_command(cmd) → step(). Ground-truth "
                          "getters are for evaluation only. Not thread-safe.")
      .def(py::init<MujocoRobotOptions>(), py::arg("options"))
      .def_property_readonly("num_actuators", &MujocoRobot::numActuators)
      .def_property_readonly("actuator_names", &MujocoRobot::actuatorNames)
      .def_property_readonly("ctrl_lower", &MujocoRobot::ctrlLower, "[N·m] per actuator")
      .def_property_readonly("ctrl_upper", &MujocoRobot::ctrlUpper, "[N·m] per actuator")
      .def_property_readonly("timestep", &MujocoRobot::timestep)
      .def_property_readonly("nq", &MujocoRobot::nq)
      .def_property_readonly("nv", &MujocoRobot::nv)
      .def_property_readonly("total_mass", &MujocoRobot::totalMass)
      .def_property_readonly("sole_mass", &MujocoRobot::soleMass)
      .def_property_readonly("options", &MujocoRobot::options)
      .def(
          "reset",
          [](MujocoRobot& r, std::optional<VecX> qpos) { r.reset(qpos ? &*qpos : nullptr); },
          py::arg("qpos") = py::none(), "to the MJCF's nominal configuration (or qpos), then mj_forward")
      .def(
          "read_sensors",
          [](MujocoRobot& r, SensorFrame* out) -> py::object {
            if (out) {  // fill the caller's frame (no new object per tick)
              r.readSensors(*out);
              return py::none();
            }
            SensorFrame f;
            f.resize(r.numActuators());
            r.readSensors(f);
            return py::cast(std::move(f));
          },
          py::arg("out") = nullptr, "a new SensorFrame, or fills `out` and returns None")
      .def("apply_command", &MujocoRobot::applyCommand, py::arg("cmd"))
      .def_property_readonly("substeps", &MujocoRobot::substeps, "physics steps per tick (the MJCF's numeric poise_substeps)")
      .def("step", &MujocoRobot::step, py::arg("n") = 1, py::call_guard<py::gil_scoped_release>())
      .def(
          "apply_external_force",
          [](MujocoRobot& r, const py::object& body, const Vec3& f, const Vec3& tau) {
            if (py::isinstance<py::str>(body))
              r.applyExternalForce(body.cast<std::string>(), f, tau);
            else
              r.applyExternalForce(body.cast<int>(), f, tau);
          },
          py::arg("body"), py::arg("force_world"), py::arg("torque_world") = Vec3::Zero(),
          "at the body origin, world frame; persists until changed or reset")
      .def("run_open_loop", &MujocoRobot::runOpenLoop, py::arg("ticks"), py::arg("cmd"),
           py::call_guard<py::gil_scoped_release>(),
           "ticks × (read_sensors, apply_command(cmd), step()); returns the wall-clock seconds")
      .def("body_id", &MujocoRobot::bodyId, py::arg("name"))
      // ground truth (evaluation only)
      .def_property_readonly("time", &MujocoRobot::time)
      .def("base_position", &MujocoRobot::basePosition)
      .def("base_quaternion", &MujocoRobot::baseQuaternion, "(w, x, y, z)")
      .def("base_rotation", &MujocoRobot::baseRotation, "R_world_base")
      .def("base_linear_velocity", &MujocoRobot::baseLinearVelocity, "body origin, world frame")
      .def("base_angular_velocity_world", &MujocoRobot::baseAngularVelocityWorld)
      .def("base_angular_velocity_body", &MujocoRobot::baseAngularVelocityBody)
      .def("com_position", &MujocoRobot::comPosition, "world")
      .def("com_velocity", &MujocoRobot::comVelocity, "world")
      .def("qpos", [](const MujocoRobot& r) { return VecX(r.qpos()); })
      .def("qvel", [](const MujocoRobot& r) { return VecX(r.qvel()); })
      .def("set_state", &MujocoRobot::setState, py::arg("qpos"), py::arg("qvel"))
      .def(
          "ankle_angles", [](const MujocoRobot& r, const py::object& side) { return r.ankleAngles(sideIndex(side)); },
          py::arg("side"), "truth [roll, pitch] [rad] of 'left' / 'right'")
      .def("applied_control", [](const MujocoRobot& r) { return VecX(r.appliedControl()); })
      .def("contacts", [](const MujocoRobot& r) { return contactsDict(r, r.contacts()); })
      .def("counters", [](const MujocoRobot& r) { return countersDict(r.counters()); });

  m.def("closed_loop_log_arrays", &closedLoopLogArrays, py::arg("log"),
        "Every column of a poise.ClosedLoopLog as numpy arrays trimmed to log.size ticks: (rows, ticks) "
        "matrices, (ticks,) vectors. Units and frames: see ClosedLoopLog in poise/sim/closed_loop.hpp. "
        "wbc_wrench (12, ticks): left f, τ, right f, τ, world axes at the soles; momentum (8, ticks): "
        "l̇_ref xyz, τ_ankle xy, τ_hip xy, hip strategy; ft_wrench (12, ticks): measured, sensor frames; contact (2, ticks); "
        "joint_torque (num_actuators, ticks): joint-space torque of the command (ankle cranks' rows: roll, "
        "pitch); qpos_frames (nq, frames) ground-truth MuJoCo qpos at video_fps, qpos_frame_tick their ticks.");
}

}  // namespace poise::bindings
