// poise._core — the walking references of the 1 kHz tick: PlanMailbox (the
// MPC → tick hand-over), WalkingReferenceConfig, WalkingReference (attached
// to a BalanceController with set_reference_source), its MpcRequest and
// telemetry. poise.mpc schedules the MPC against these.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "fields_binding.hpp"
#include "poise/control/balance/balance_controller.hpp"
#include "poise/control/walking/walking_reference.hpp"

namespace py = pybind11;

namespace poise::bindings {

void expose_walking(py::module_& m) {
  py::class_<PlanMailbox>(m, "PlanMailbox",
                          "Single-slot, wait-free hand-over of the latest LipmPlan (writer: MPC scheduler, "
                          "reader: the 1 kHz tick)")
      .def(py::init<int>(), py::arg("horizon_steps"))
      .def_property_readonly("horizon_steps", &PlanMailbox::horizonSteps)
      .def("post", &PlanMailbox::post, py::arg("plan"), py::arg("t_state"),
           "Publish a copy of `plan`, solved from the state at the tick clock t_state [s]; False if mis-sized")
      .def_property_readonly("posted", &PlanMailbox::posted, "plans published so far");

  py::class_<WalkingReferenceConfig> wcfg(m, "WalkingReferenceConfig", "Walking references of the 1 kHz tick");
  wcfg.def(py::init<>());
  defFields(wcfg);
  wcfg.def("validate", &WalkingReferenceConfig::validate);

  py::class_<MpcRequest>(m, "MpcRequest", "What the next MPC solve starts from (world frame)")
      .def_readonly("valid", &MpcRequest::valid, "False: no plan wanted now")
      .def_readonly("t_state", &MpcRequest::t_state, "stamp the plan with this tick clock [s]")
      .def_readonly("stance_side", &MpcRequest::stance_side)
      .def_readonly("p_stance_world", &MpcRequest::p_stance_world, "[m]")
      .def_readonly("stance_yaw", &MpcRequest::stance_yaw, "[rad]")
      .def_readonly("time_remaining", &MpcRequest::time_remaining, "τ [s]")
      .def_readonly("c_com_world", &MpcRequest::c_com_world, "estimated CoM [m]")
      .def_readonly("v_com_world", &MpcRequest::v_com_world, "estimated CoM velocity [m/s]")
      .def_readonly("c_ref_world", &MpcRequest::c_ref_world, "CoM reference at t_state [m]")
      .def_readonly("v_ref_world", &MpcRequest::v_ref_world, "CoM velocity reference at t_state [m/s]");

  py::class_<WalkingTelemetry>(m, "WalkingTelemetry")
      .def_readonly("phase", &WalkingTelemetry::phase)
      .def_readonly("step_index", &WalkingTelemetry::step_index)
      .def_readonly("zmp_ref", &WalkingTelemetry::zmp_ref, "[m] world")
      .def_readonly("zmp_measured", &WalkingTelemetry::zmp_measured, "from the measured F/T [m] world")
      .def_readonly("plan_age", &WalkingTelemetry::plan_age, "[s]")
      .def_readonly("plans_used", &WalkingTelemetry::plans_used)
      .def_readonly("footsteps_rejected", &WalkingTelemetry::footsteps_rejected)
      .def_readonly("touchdown_overdue", &WalkingTelemetry::touchdown_overdue);

  py::class_<WalkingReference>(m, "WalkingReference",
                               "Writes the BalanceController's WBC references while walking (attach with "
                               "BalanceController.set_reference_source)")
      .def(py::init<const WalkingReferenceConfig&, PlanMailbox&>(), py::arg("config"), py::arg("mailbox"),
           py::keep_alive<1, 3>())
      .def("request_start", &WalkingReference::requestStart, py::arg("first_swing"),
           py::arg("v_start_heading") = Vec2::Zero(),
           "v_start_heading: the first velocity command (forward, lateral) [m/s]; the initiation aims at its gait "
           "(with command limits set: at what a start from rest can reach, walk_start_command)")
      .def("set_command_limits", &WalkingReference::setCommandLimits, py::arg("limits"),
           "WalkCommandLimits (from_mpc_config of the planning MPC): request_start saturates its velocity with them")
      .def_property_readonly("has_command_limits", &WalkingReference::hasCommandLimits)
      .def_property_readonly("start_velocity", &WalkingReference::startVelocity,
                             "the start velocity the last request_start used (heading frame) [m/s]")
      .def("request_stop", &WalkingReference::requestStop)
      .def_property_readonly("time", &WalkingReference::time, "tick clock since activation [s]")
      .def_property_readonly("mpc_request", &WalkingReference::mpcRequest)
      .def_property_readonly("telemetry", &WalkingReference::telemetry)
      .def_property_readonly("phase", [](const WalkingReference& w) { return w.gait().phase; })
      .def_property_readonly("single_support_duration",
                             [](const WalkingReference& w) { return w.scheduler().singleSupportDuration(); })
      .def_property_readonly("double_support_duration",
                             [](const WalkingReference& w) { return w.scheduler().doubleSupportDuration(); })
      .def_property_readonly("omega", &WalkingReference::omega, "[1/s]")
      .def_property_readonly("config", &WalkingReference::config);
}

}  // namespace poise::bindings
