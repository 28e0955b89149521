// poise._core — the composed controller (BalanceController) and its C++
// closed loop with the simulated robot (ClosedLoopSimulation). run() releases
// the GIL: the whole simulation runs in C++.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "poise/control/balance/balance_controller.hpp"
#include "poise/sim/closed_loop.hpp"

namespace py = pybind11;

namespace poise::bindings {

void expose_balance(py::module_& m) {
  py::class_<BalanceControllerConfig>(m, "BalanceControllerConfig", "Configuration of the composed 1 kHz controller")
      .def(py::init<>())
      .def_readwrite("actuator_names", &BalanceControllerConfig::actuator_names, "bus/simulator actuator order")
      .def_readwrite("ankle_geometry", &BalanceControllerConfig::ankle_geometry, "[left, right] AnkleGeometry")
      .def_readwrite("wbc", &BalanceControllerConfig::wbc)
      .def_readwrite("ekf", &BalanceControllerConfig::ekf)
      .def_readwrite("dt", &BalanceControllerConfig::dt, "[s]")
      .def_readwrite("angular_momentum_damping", &BalanceControllerConfig::angular_momentum_damping, "[1/s]")
      .def_readwrite("damping_kd", &BalanceControllerConfig::damping_kd, "safe-mode damping [N·m·s/rad]")
      .def_readwrite("kinematics_std", &BalanceControllerConfig::kinematics_std, "[m]")
      .def("validate", &BalanceControllerConfig::validate);

  py::enum_<ControllerStatus>(m, "ControllerStatus")
      .value("ok", ControllerStatus::kOk)
      .value("not_active", ControllerStatus::kNotActive)
      .value("wbc_fallback", ControllerStatus::kWbcFallback)
      .value("estimator_fault", ControllerStatus::kEstimatorFault)
      .value("input_fault", ControllerStatus::kInputFault);

  py::class_<BalanceController>(m, "BalanceController", "sensors → ankle FK → EKF → WBC → actuator commands (RT-safe tick)")
      .def(py::init<const RobotModel&, const BalanceControllerConfig&>(), py::arg("model"), py::arg("config"),
           py::keep_alive<1, 2>())
      .def_property_readonly("num_actuators", &BalanceController::numActuators)
      .def_property_readonly("active", &BalanceController::active)
      .def("activate", &BalanceController::activate, py::arg("frame"))
      .def("update", &BalanceController::update, py::arg("frame"), py::arg("command"),
           py::call_guard<py::gil_scoped_release>());

  py::class_<Push>(m, "Push", "External force on the pelvis over a time window")
      .def(py::init([](const Vec3& f, double start, double duration) { return Push{f, start, duration}; }),
           py::arg("force_world"), py::arg("start"), py::arg("duration") = 0.1)
      .def_readwrite("force_world", &Push::force_world)
      .def_readwrite("start", &Push::start)
      .def_readwrite("duration", &Push::duration);

  py::class_<FallCriteria>(m, "FallCriteria", "When a run counts as a fall (ground truth)")
      .def(py::init<>())
      .def_readwrite("min_base_height", &FallCriteria::min_base_height, "[m]")
      .def_readwrite("max_tilt", &FallCriteria::max_tilt, "[rad]")
      .def_readwrite("non_foot_contact", &FallCriteria::non_foot_contact);

  py::class_<ClosedLoopSummary>(m, "ClosedLoopSummary")
      .def_readonly("fell", &ClosedLoopSummary::fell)
      .def_readonly("fall_reason", &ClosedLoopSummary::fall_reason)
      .def_readonly("duration_s", &ClosedLoopSummary::duration_s)
      .def_readonly("wall_s", &ClosedLoopSummary::wall_s)
      .def_readonly("realtime_factor", &ClosedLoopSummary::realtime_factor)
      .def_readonly("tick_us_median", &ClosedLoopSummary::tick_us_median)
      .def_readonly("tick_us_p99", &ClosedLoopSummary::tick_us_p99)
      .def_readonly("qp_failures", &ClosedLoopSummary::qp_failures)
      .def_readonly("damping_ticks", &ClosedLoopSummary::damping_ticks)
      .def_readonly("estimator_velocity_rmse_mps", &ClosedLoopSummary::estimator_velocity_rmse_mps)
      .def_readonly("estimator_orientation_rmse_deg", &ClosedLoopSummary::estimator_orientation_rmse_deg)
      .def_readonly("com_drift_mm", &ClosedLoopSummary::com_drift_mm)
      .def_readonly("min_capture_point_margin_m", &ClosedLoopSummary::min_capture_point_margin_m)
      .def_readonly("max_energy_J", &ClosedLoopSummary::max_energy_J)
      .def_readonly("fall_predicted", &ClosedLoopSummary::fall_predicted);

  py::class_<ClosedLoopLog>(m, "ClosedLoopLog", "Per-tick log (columns: ticks)")
      .def(py::init<>())
      .def_readonly("size", &ClosedLoopLog::size)
      .def_readonly("time", &ClosedLoopLog::time)
      .def_readonly("base_position_true", &ClosedLoopLog::base_position_true)
      .def_readonly("base_position_est", &ClosedLoopLog::base_position_est)
      .def_readonly("base_velocity_true", &ClosedLoopLog::base_velocity_true)
      .def_readonly("base_velocity_est", &ClosedLoopLog::base_velocity_est)
      .def_readonly("orientation_error", &ClosedLoopLog::orientation_error)
      .def_readonly("com_true", &ClosedLoopLog::com_true)
      .def_readonly("com_ref", &ClosedLoopLog::com_ref)
      .def_readonly("zmp", &ClosedLoopLog::zmp)
      .def_readonly("capture_point", &ClosedLoopLog::capture_point, "rows: x, y, margin [m]")
      .def_readonly("energy", &ClosedLoopLog::energy, "energy fall indicator [J]")
      .def_readonly("tick_us", &ClosedLoopLog::tick_us)
      .def_readonly("qp_iterations", &ClosedLoopLog::qp_iterations)
      .def_readonly("status", &ClosedLoopLog::status)
      .def_readonly("command", &ClosedLoopLog::command);

  py::class_<ClosedLoopSimulation>(m, "ClosedLoopSimulation", "BalanceController + MujocoRobot at 1 kHz, in C++")
      .def(py::init<sim::MujocoRobot&, BalanceController&, FallCriteria>(), py::arg("robot"), py::arg("controller"),
           py::arg("fall") = FallCriteria{}, py::keep_alive<1, 2>(), py::keep_alive<1, 3>())
      .def("run", &ClosedLoopSimulation::run, py::arg("duration"), py::arg("pushes") = std::vector<Push>{},
           py::arg("log") = nullptr, py::call_guard<py::gil_scoped_release>());
}

}  // namespace poise::bindings
