// poise._core: the virtual robot (poise/sim/virtual_robot.hpp) — MuJoCo
// behind the real bus protocols, with fault injection. Thin: options and
// counters as plain attributes, run() releases the GIL so that another Python
// thread (or a signal handler) can call stop(). The bus section comes from an
// RtConfig (VirtualRobotOptions.from_config; RtConfig is bound with the rt loader).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "poise/sim/virtual_robot.hpp"

namespace py = pybind11;

namespace poise::bindings {

void expose_virtual_robot(py::module_& m) {
  using faults::LinkFaultCounters;
  using faults::LinkFaultRates;
  using namespace poise::sim;

  py::enum_<VirtualRobotMode>(m, "VirtualRobotMode")
      .value("LOCKSTEP", VirtualRobotMode::kLockstep, "one physics step per control tick, replies after the step")
      .value("REALTIME", VirtualRobotMode::kRealtime, "1 kHz on absolute deadlines, latest commands held");

  py::class_<LinkFaultRates>(m, "LinkFaultRates", "Per-unit fault probabilities of one link direction (sum ≤ 1)")
      .def(py::init<>())
      .def_readwrite("loss", &LinkFaultRates::loss)
      .def_readwrite("corrupt", &LinkFaultRates::corrupt, "malformed at our protocol layer (the receiver rejects it)")
      .def_readwrite("duplicate", &LinkFaultRates::duplicate)
      .def_readwrite("delay", &LinkFaultRates::delay)
      .def_readwrite("delay_ticks", &LinkFaultRates::delay_ticks, "[ticks] 1..16");

  py::class_<LinkFaultCounters>(m, "LinkFaultCounters")
      .def_readonly("units", &LinkFaultCounters::units)
      .def_readonly("dropped", &LinkFaultCounters::dropped)
      .def_readonly("corrupted", &LinkFaultCounters::corrupted)
      .def_readonly("duplicated", &LinkFaultCounters::duplicated)
      .def_readonly("delayed", &LinkFaultCounters::delayed)
      .def_readonly("delay_overflow", &LinkFaultCounters::delay_overflow)
      .def_property_readonly("injected", &LinkFaultCounters::injected);

  py::enum_<DeviceFaultKind>(m, "DeviceFaultKind")
      .value("MOTOR_FAULT", DeviceFaultKind::kMotorFault)
      .value("SENSOR_STOP", DeviceFaultKind::kSensorStop)
      .value("SENSOR_INVALID", DeviceFaultKind::kSensorInvalid);

  py::class_<DeviceFault>(m, "DeviceFault", "A device fault over [start, start + duration) of sim time [s]")
      .def(py::init([](DeviceFaultKind kind, int index, double start, double duration, std::uint16_t code) {
             return DeviceFault{kind, index, start, duration, code};
           }),
           py::arg("kind"), py::arg("index") = 0, py::arg("start") = 0.0,
           py::arg("duration") = std::numeric_limits<double>::infinity(), py::arg("code") = 0x2310)
      .def_readwrite("kind", &DeviceFault::kind)
      .def_readwrite("index", &DeviceFault::index, "actuator (bus order) or sensor (0 IMU, 1 left F/T, 2 right F/T)")
      .def_readwrite("start", &DeviceFault::start, "[s]")
      .def_readwrite("duration", &DeviceFault::duration, "[s]")
      .def_readwrite("code", &DeviceFault::code);

  py::class_<FaultOptions>(m, "FaultOptions", "Fault injection, deterministic from the seed")
      .def(py::init<>())
      .def_readwrite("seed", &FaultOptions::seed)
      .def_readwrite("to_robot", &FaultOptions::to_robot)
      .def_readwrite("to_controller", &FaultOptions::to_controller)
      .def_readwrite("device_faults", &FaultOptions::device_faults)
      .def("validate", &FaultOptions::validate, py::arg("num_actuators"));

  py::class_<VirtualRobotOptions>(m, "VirtualRobotOptions")
      .def(py::init<>())
      .def_static("from_config", &VirtualRobotOptions::fromConfig, py::arg("config"),
                  py::arg("mode") = VirtualRobotMode::kRealtime,
                  "robot.xml from config.robot.mjcf_path, bus and actuator names from the config")
      .def_readwrite("robot", &VirtualRobotOptions::robot)
      .def_readwrite("actuator_names", &VirtualRobotOptions::actuator_names)
      .def_readwrite("mode", &VirtualRobotOptions::mode)
      .def_readwrite("faults", &VirtualRobotOptions::faults)
      .def_readwrite("pushes", &VirtualRobotOptions::pushes)
      .def_readwrite("fall", &VirtualRobotOptions::fall)
      .def_readwrite("stop_on_fall", &VirtualRobotOptions::stop_on_fall)
      .def_readwrite("duration", &VirtualRobotOptions::duration, "[s] sim time; 0 = until stop()")
      .def_readwrite("bind_address", &VirtualRobotOptions::bind_address)
      .def_readwrite("set_timeout_us", &VirtualRobotOptions::set_timeout_us)
      .def_readwrite("poll_timeout_us", &VirtualRobotOptions::poll_timeout_us)
      .def_readwrite("trajectory_period", &VirtualRobotOptions::trajectory_period, "true-CoM sample period [s]")
      .def_readwrite("trajectory_capacity", &VirtualRobotOptions::trajectory_capacity, "samples preallocated (0: none)")
      .def("validate", &VirtualRobotOptions::validate);

  py::class_<VirtualRobotCounters>(m, "VirtualRobotCounters")
      .def_readonly("steps", &VirtualRobotCounters::steps)
      .def_readonly("commands", &VirtualRobotCounters::commands)
      .def_readonly("sets_complete", &VirtualRobotCounters::sets_complete)
      .def_readonly("sets_repeated", &VirtualRobotCounters::sets_repeated)
      .def_readonly("sets_timed_out", &VirtualRobotCounters::sets_timed_out)
      .def_readonly("frames_received", &VirtualRobotCounters::frames_received)
      .def_readonly("rejected", &VirtualRobotCounters::rejected)
      .def_readonly("malformed", &VirtualRobotCounters::malformed)
      .def_readonly("oversized", &VirtualRobotCounters::oversized)
      .def_readonly("wrong_version", &VirtualRobotCounters::wrong_version)
      .def_readonly("out_of_sequence", &VirtualRobotCounters::out_of_sequence)
      .def_readonly("lost", &VirtualRobotCounters::lost)
      .def_readonly("send_failed", &VirtualRobotCounters::send_failed)
      .def_readonly("non_finite_torques", &VirtualRobotCounters::non_finite_torques)
      .def_readonly("overruns", &VirtualRobotCounters::overruns)
      .def_readonly("to_robot", &VirtualRobotCounters::to_robot)
      .def_readonly("to_controller", &VirtualRobotCounters::to_controller)
      .def_readonly("motor_fault_ticks", &VirtualRobotCounters::motor_fault_ticks)
      .def_readonly("sensor_stop_ticks", &VirtualRobotCounters::sensor_stop_ticks)
      .def_readonly("sensor_invalid_ticks", &VirtualRobotCounters::sensor_invalid_ticks)
      .def_readonly("device_faults_started", &VirtualRobotCounters::device_faults_started)
      .def_property_readonly("faults_injected", &VirtualRobotCounters::faultsInjected);

  py::class_<VirtualRobotSummary>(m, "VirtualRobotSummary")
      .def_readonly("fell", &VirtualRobotSummary::fell)
      .def_readonly("fall_reason", &VirtualRobotSummary::fall_reason)
      .def_readonly("fall_time", &VirtualRobotSummary::fall_time, "[s] sim time of the fall (−1: none)")
      .def_readonly("fall_monotonic", &VirtualRobotSummary::fall_monotonic,
                    "[s] CLOCK_MONOTONIC at the fall (−1: none), to line up with poise_rt's states_monotonic_s")
      .def_readonly("stopped", &VirtualRobotSummary::stopped)
      .def_readonly("steps", &VirtualRobotSummary::steps)
      .def_readonly("sim_time", &VirtualRobotSummary::sim_time, "[s]")
      .def_readonly("wall_time", &VirtualRobotSummary::wall_time, "[s]")
      .def_readonly("max_abs_torque", &VirtualRobotSummary::max_abs_torque, "[N·m]")
      .def_property_readonly(
          "com_trajectory",
          [](const VirtualRobotSummary& s) {
            Eigen::Matrix<double, Eigen::Dynamic, 5, Eigen::RowMajor> out(static_cast<Eigen::Index>(s.com_trajectory.size()), 5);
            for (std::size_t i = 0; i < s.com_trajectory.size(); ++i) {
              const auto& p = s.com_trajectory[i];
              out.row(static_cast<Eigen::Index>(i)) << p.t, p.monotonic, p.com.x(), p.com.y(), p.com.z();
            }
            return out;
          },
          "the true CoM every trajectory_period: rows (sim time [s], CLOCK_MONOTONIC [s], x, y, z [m])")
      .def_readonly("counters", &VirtualRobotSummary::counters);

  py::class_<VirtualRobot>(m, "VirtualRobot",
                           "MuJoCo robot behind the real bus protocols. run() blocks (GIL released); "
                           "stop() from another thread ends it.")
      .def(py::init<VirtualRobotOptions>(), py::arg("options"))
      .def_property_readonly("port", &VirtualRobot::port, "the UDP port it listens on")
      .def_property_readonly("num_actuators", &VirtualRobot::numActuators)
      .def("run", &VirtualRobot::run, py::call_guard<py::gil_scoped_release>())
      .def("stop", &VirtualRobot::stop)
      .def_property_readonly("running", &VirtualRobot::running)
      .def_property_readonly("steps", &VirtualRobot::steps)
      .def("counters", &VirtualRobot::counters, "a copy; call while run() is not running")
      .def_property_readonly("robot", py::overload_cast<>(&VirtualRobot::robot), py::return_value_policy::reference_internal,
                             "the simulated robot (ground truth); touch it only while run() is not running");
}

}  // namespace poise::bindings
