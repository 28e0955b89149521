// poise._core — the walking references of the 1 kHz tick: PlanMailbox (the
// MPC → tick hand-over), WalkingReferenceConfig, WalkingReference (attached
// to a BalanceController with set_reference_source), its MpcRequest and
// telemetry, and the MpcScheduler (poise.mpc wraps it for the simulation;
// poise_rt runs the same one on its MPC thread).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>

#include "fields_binding.hpp"
#include "poise/control/balance/balance_controller.hpp"
#include "poise/control/walking/mpc_scheduler.hpp"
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

  py::class_<SupportBaseSteppingConfig> sbs(m, "SupportBaseSteppingConfig",
                                            "walking: support-base planning re-plans a swing whose MPC footstep "
                                            "cannot catch the robot");
  sbs.def(py::init<>());
  defFields(sbs);
  sbs.def("validate", &SupportBaseSteppingConfig::validate);
  py::class_<SupportBaseSteppingState>(m, "SupportBaseSteppingState", "walking's support-base planning in the last tick")
      .def_readonly("active", &SupportBaseSteppingState::active, "this swing lands where the planner puts it")
      .def_readonly("steps", &SupportBaseSteppingState::steps, "swings re-planned since activation")
      .def_readonly("capture_distance", &SupportBaseSteppingState::capture_distance,
                    "the predicted capture point's signed distance to the MPC's support base [m] (> 0 inside)")
      .def_readonly("swing_duration", &SupportBaseSteppingState::swing_duration,
                    "the re-planned swing's duration since its lift-off [s] (0 while the MPC's footstep stands)")
      .def_readonly("cop", &SupportBaseSteppingState::cop, "the stance sole's pivot of the prediction [m]")
      .def_readonly("plan", &SupportBaseSteppingState::plan);

  py::class_<WalkingReferenceConfig> wcfg(m, "WalkingReferenceConfig", "Walking references of the 1 kHz tick");
  wcfg.def(py::init<>());
  defFields(wcfg);
  wcfg.def("validate", &WalkingReferenceConfig::validate);

  py::class_<MpcRequest>(m, "MpcRequest", "What the next MPC solve starts from (world frame)")
      .def(py::init<>())
      .def_readwrite("valid", &MpcRequest::valid, "False: no plan wanted now")
      .def_readwrite("t_state", &MpcRequest::t_state, "stamp the plan with this tick clock [s]")
      .def_readwrite("stance_side", &MpcRequest::stance_side)
      .def_readwrite("p_stance_world", &MpcRequest::p_stance_world, "[m]")
      .def_readwrite("stance_yaw", &MpcRequest::stance_yaw, "[rad]")
      .def_readwrite("time_remaining", &MpcRequest::time_remaining, "τ [s]")
      .def_readwrite("c_com_world", &MpcRequest::c_com_world, "estimated CoM [m]")
      .def_readwrite("v_com_world", &MpcRequest::v_com_world, "estimated CoM velocity [m/s]")
      .def_readwrite("c_ref_world", &MpcRequest::c_ref_world, "CoM reference at t_state [m]")
      .def_readwrite("v_ref_world", &MpcRequest::v_ref_world, "CoM velocity reference at t_state [m/s]");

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
      .def_property_readonly("support_base", &WalkingReference::supportBase,
                             "support-base planning's state in the last tick (SupportBaseSteppingState)")
      .def_property_readonly("config", &WalkingReference::config);

  py::class_<MpcSchedulerConfig> scfg(m, "MpcSchedulerConfig", "The MPC scheduler's period, state feedback and stop");
  scfg.def(py::init<>());
  defFields(scfg);
  scfg.def("validate", &MpcSchedulerConfig::validate, "Raises ValueError naming the field, its value and the valid range");

  py::class_<GaitSnapshot>(m, "GaitSnapshot", "What the MPC scheduler reads of the tick (a copy)")
      .def(py::init<>())
      .def(py::init([](const WalkingReference& w) { return gaitSnapshot(w); }), py::arg("walking"),
           "the copy of a WalkingReference's request, phase and step index")
      .def_readwrite("request", &GaitSnapshot::request, "MpcRequest")
      .def_readwrite("phase", &GaitSnapshot::phase, "GaitPhase")
      .def_readwrite("step_index", &GaitSnapshot::step_index);

  py::enum_<GaitCommand::Kind>(m, "GaitCommandKind", "What the scheduler asks of the gait")
      .value("none", GaitCommand::Kind::kNone)
      .value("start", GaitCommand::Kind::kStart)
      .value("stop", GaitCommand::Kind::kStop);
  py::class_<GaitCommand>(m, "GaitCommand", "A start or stop for WalkingReference (apply_to)")
      .def(py::init<>())
      .def_readwrite("kind", &GaitCommand::kind)
      .def_readwrite("first_swing", &GaitCommand::first_swing)
      .def_readwrite("v_start_heading", &GaitCommand::v_start_heading, "the start velocity [m/s] (heading frame)")
      .def(
          "apply_to", [](const GaitCommand& c, WalkingReference& w) { applyGaitCommand(c, w); }, py::arg("walking"),
          "request_start / request_stop on `walking` (nothing for kind none)");

  py::class_<MpcSchedulerCounters>(m, "MpcSchedulerCounters")
      .def_readonly("solves", &MpcSchedulerCounters::solves)
      .def_readonly("not_converged", &MpcSchedulerCounters::not_converged)
      .def_readonly("liftoff_solves", &MpcSchedulerCounters::liftoff_solves)
      .def_readonly("saturated_solves", &MpcSchedulerCounters::saturated_solves)
      .def_readonly("rate_limited_solves", &MpcSchedulerCounters::rate_limited_solves)
      .def_readonly("invalid_commands", &MpcSchedulerCounters::invalid_commands)
      .def_readonly("command_saturated", &MpcSchedulerCounters::command_saturated);

  py::class_<MpcScheduler>(m, "MpcScheduler",
                           "The MPC scheduling logic (C++): feedback blending, the walking command's saturation "
                           "and rate limit, the stop sequence. poise.mpc.MpcScheduler drives it against a "
                           "WalkingReference; poise_rt runs it on its MPC thread")
      .def(py::init<const MpcSchedulerConfig&, LipmMpc&, const WalkingReferenceConfig&, PlanMailbox&,
                    const WalkCommand&>(),
           py::arg("config"), py::arg("mpc"), py::arg("walking"), py::arg("mailbox"), py::arg("command") = WalkCommand{},
           py::keep_alive<1, 3>(), py::keep_alive<1, 5>(),
           "Plans with `mpc` for a WalkingReference of config `walking` and posts to `mailbox`; ValueError on a "
           "mismatch (T_ss + T_ds vs the MPC's T_s, z_com, the mailbox's horizon) or a bad config field")
      .def_property_readonly("config", &MpcScheduler::config)
      .def_property_readonly("limits", &MpcScheduler::limits, "WalkCommandLimits (set them on the WalkingReference)")
      .def_property_readonly("limiter", py::overload_cast<>(&MpcScheduler::limiter), py::return_value_policy::reference_internal)
      .def("set_command", &MpcScheduler::setCommand, py::arg("command"),
           "New WalkCommand from the next solve; returns saturate_walk_command's status bits")
      .def_property_readonly("command", &MpcScheduler::command)
      .def_property_readonly("reachable", &MpcScheduler::reachable, "the nearest reachable command (no rate limit)")
      .def_property_readonly("applied", &MpcScheduler::applied, "what the MPC saw last")
      .def(
          "start",
          [](MpcScheduler& s, const GaitSnapshot& g, std::optional<FootSide> first_swing) {
            return s.start(g, first_swing ? &*first_swing : nullptr);
          },
          py::arg("gait"), py::arg("first_swing") = py::none(), "GaitCommand: the start to ask of the gait")
      .def("stop", &MpcScheduler::stop, py::arg("gait"), "GaitCommand: the gait's stop now, or none (pending)")
      .def_property_readonly("stop_pending", &MpcScheduler::stopPending)
      .def(
          "step",
          [](MpcScheduler& s, const GaitSnapshot& g) {
            GaitCommand out;
            bool posted;
            {
              py::gil_scoped_release release;
              posted = s.step(g, out);
            }
            return py::make_tuple(posted, out);
          },
          py::arg("gait"), "One cycle: (posted, GaitCommand: a stop to ask of the gait now, or none)")
      .def_property_readonly("counters", &MpcScheduler::counters)
      .def_property_readonly("plan", &MpcScheduler::plan, "the MPC's last plan (a copy)")
      .def_property_readonly("last_solve_s", [](const MpcScheduler& s) { return 1e-9 * static_cast<double>(s.lastSolveNs()); },
                             "the last solve's duration [s]");
}

}  // namespace poise::bindings
