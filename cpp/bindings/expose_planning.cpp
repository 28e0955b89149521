// poise._core — the LIPM footstep MPC (LipmMpcConfig, LipmMpc, LipmPlan) and
// the LIPM's exact discretization; the 1 kHz walking pieces between MPC
// updates (SwingTrajectory, GaitScheduler). Thin: the configs are plain
// attributes (validated by the constructors: ValueError naming the field);
// solve() releases the GIL and returns a copy of the plan, whose arrays are
// numpy; GaitScheduler.update() returns a copy of the tick's GaitOutput.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>

#include "fields_binding.hpp"
#include "poise/planning/gait_scheduler.hpp"
#include "poise/planning/lipm_mpc.hpp"
#include "poise/planning/swing_trajectory.hpp"
#include "poise/planning/walk_command.hpp"

namespace py = pybind11;

namespace poise::bindings {

namespace {
void expose_gait(py::module_& m);
void expose_walk_command(py::module_& m);
}  // namespace

void expose_planning(py::module_& m) {
  m.def("lipm_omega", &lipmOmega, py::arg("gravity"), py::arg("z_com"), "ω = √(g / z_com) [1/s]");
  m.def("lipm_A", &lipmA, py::arg("omega"), py::arg("t"),
        "A(t) = [[cosh ωt, sinh ωt/ω], [ω sinh ωt, cosh ωt]]: x = (c, ċ) over t [s], ZMP held");
  m.def("lipm_B", &lipmB, py::arg("omega"), py::arg("t"), "B(t) = [1 − cosh ωt, −ω sinh ωt]: the held ZMP's input");
  m.def("lipm_in_step", &lipmInStep, py::arg("omega"), py::arg("x0"), py::arg("p_zmp"), py::arg("t"),
        "(c [m], ċ [m/s]) at t [s] after x0 = (c, ċ) with the ZMP held at p_zmp [m] (one axis)");

  py::enum_<FootSide>(m, "FootSide", "Sign of a foot's lateral offset")
      .value("left", FootSide::kLeft)
      .value("right", FootSide::kRight);
  py::enum_<VelocityCost>(m, "VelocityCost", "Which CoM velocity the MPC's Q term tracks")
      .value("step_average", VelocityCost::kStepAverage, "(c_{k+1} − c_k) / T_s: the walking speed (default)")
      .value("boundary", VelocityCost::kBoundary, "ċ at the end of each step (the Parallel Ankle Kinematics and Momentum Coordination paper's literal reading)");
  py::enum_<LipmMpcStatus>(m, "LipmMpcStatus")
      .value("solved", LipmMpcStatus::kSolved)
      .value("not_converged", LipmMpcStatus::kNotConverged, "plan = nominal footsteps projected onto the reachable set")
      .value("invalid_input", LipmMpcStatus::kInvalidInput, "non-finite input: the previous plan is kept");

  py::class_<LipmMpcConfig> cfg(m, "LipmMpcConfig",
                                "LIPM footstep MPC parameters (Parallel Ankle Kinematics and Momentum Coordination §4.1 defaults, max_step_length 0.25 m so that "
                                "0.48 m/s is reachable); validated by LipmMpc(config)");
  cfg.def(py::init<>());
  defFields(cfg);
  cfg.def("validate", &LipmMpcConfig::validate, "Raises ValueError naming the field, its value and the valid range");

  py::class_<LipmPlan>(m, "LipmPlan", "One MPC solution (world frame, SI units)")
      .def_readonly("status", &LipmPlan::status)
      .def_readonly("qp_iterations", &LipmPlan::qp_iterations)
      .def_readonly("qp_status", &LipmPlan::qp_status, "ProxQP's QPSolverOutput (0 = solved), diagnostics")
      .def_readonly("omega", &LipmPlan::omega, "[1/s]")
      .def_readonly("step_duration", &LipmPlan::step_duration, "T_s [s]")
      .def_readonly("time_remaining", &LipmPlan::time_remaining, "τ: time left in the stance step [s]")
      .def_readonly("c_com", &LipmPlan::c_com_world, "CoM position the plan starts from [m]")
      .def_readonly("v_com", &LipmPlan::v_com_world, "[m/s]")
      .def_readonly("p_stance", &LipmPlan::p_stance_world, "p_0 [m]")
      .def_readonly("stance_side", &LipmPlan::stance_side)
      .def_readonly("v_cmd", &LipmPlan::v_cmd_heading, "the (saturated) command the references used [m/s]")
      .def_readonly("yaw_rate_cmd", &LipmPlan::yaw_rate_cmd, "the (saturated) yaw rate they used [rad/s]")
      .def_readonly("footsteps", &LipmPlan::footsteps_world, "N × 2: p_1 … p_N [m]")
      .def_readonly("nominal_footsteps", &LipmPlan::nominal_world, "N × 2: the references p_ref [m]")
      .def_readonly("footstep_yaw", &LipmPlan::footstep_yaw, "N [rad]")
      .def_readonly("footstep_side", &LipmPlan::footstep_side, "N: +1 left, −1 right")
      .def_readonly("com_position", &LipmPlan::com_position_world,
                    "(N + 1) × 2 at the step boundaries, row 0 = end of the stance step [m]")
      .def_readonly("com_velocity", &LipmPlan::com_velocity_world, "(N + 1) × 2 [m/s]")
      .def(
          "sample",
          [](const LipmPlan& self, double t) {
            Vec2 c, v, p;
            self.sample(t, c, v, p);
            return py::make_tuple(c, v, p);
          },
          py::arg("t"), "(c_com [m], v_com [m/s], p_zmp [m]) at t [s] after the solve (exact in-step solution)");

  py::class_<LipmMpc>(m, "LipmMpc", "LIPM footstep MPC: one dense ProxQP, sized once, warm-started (RT-safe solve)")
      .def(py::init<const LipmMpcConfig&>(), py::arg("config") = LipmMpcConfig{})
      .def_property_readonly("config", &LipmMpc::config)
      .def_property_readonly("omega", &LipmMpc::omega, "[1/s]")
      .def_property_readonly("num_variables", &LipmMpc::numVariables)
      .def_property_readonly("num_inequalities", &LipmMpc::numInequalities)
      .def(
          "solve",
          [](LipmMpc& self, const Vec2& c_com, const Vec2& v_com, const Vec2& p_stance, FootSide stance_side,
             double time_remaining, const Vec2& v_cmd, double yaw_rate, double stance_yaw) {
            LipmMpcInput in;
            in.c_com_world = c_com;
            in.v_com_world = v_com;
            in.p_stance_world = p_stance;
            in.stance_side = stance_side;
            in.time_remaining = time_remaining;
            in.v_cmd_heading = v_cmd;
            in.yaw_rate_cmd = yaw_rate;
            in.stance_yaw = stance_yaw;
            {
              py::gil_scoped_release release;
              self.solve(in);
            }
            return self.plan();  // a copy, owned by Python
          },
          py::arg("c_com"), py::arg("v_com"), py::arg("p_stance"), py::arg("stance_side"), py::arg("time_remaining"),
          py::arg("v_cmd"), py::arg("yaw_rate") = 0.0, py::arg("stance_yaw") = 0.0,
          "One MPC update from the CoM state (world, [m], [m/s]), the stance foot (centre [m], side, yaw [rad]), "
          "the time left in its step [s] and the command (forward, lateral) [m/s] in the heading frame and yaw "
          "rate [rad/s]. Returns the LipmPlan; a failed solve returns a safe plan with its status.")
      .def_property_readonly("plan", &LipmMpc::plan, "the last plan");

  expose_walk_command(m);
  expose_gait(m);
}

namespace {

void expose_walk_command(py::module_& m) {
  py::class_<WalkCommand>(m, "WalkCommand",
                          "Walking command in the heading frame: forward, lateral [m/s] (left > 0), yaw rate [rad/s]")
      .def(py::init([](double f, double l, double y) { return WalkCommand{f, l, y}; }), py::arg("forward") = 0.0,
           py::arg("lateral") = 0.0, py::arg("yaw_rate") = 0.0)
      .def_readwrite("forward", &WalkCommand::forward, "[m/s]")
      .def_readwrite("lateral", &WalkCommand::lateral, "[m/s], left > 0")
      .def_readwrite("yaw_rate", &WalkCommand::yaw_rate, "[rad/s], left > 0")
      .def("__eq__", [](const WalkCommand& a, const WalkCommand& b) {
        return a.forward == b.forward && a.lateral == b.lateral && a.yaw_rate == b.yaw_rate;
      })
      .def("__repr__", [](const WalkCommand& c) {
        return "WalkCommand(forward=" + py::repr(py::float_(c.forward)).cast<std::string>() +
               ", lateral=" + py::repr(py::float_(c.lateral)).cast<std::string>() +
               ", yaw_rate=" + py::repr(py::float_(c.yaw_rate)).cast<std::string>() + ")";
      });
  py::enum_<WalkCommandStatus>(m, "WalkCommandStatus", py::arithmetic(),
                               "Bits of what the saturation did to a command (0: passed unchanged)")
      .value("ok", kWalkCommandOk)
      .value("saturated", kWalkCommandSaturated, "beyond reach: the nearest reachable command")
      .value("rate_limited", kWalkCommandRateLimited, "the applied command is still on its way to the target")
      .value("invalid", kWalkCommandInvalid, "a non-finite component: zero (stand still) was used");

  py::class_<WalkCommandLimits> lim(m, "WalkCommandLimits",
                                    "The reachable walking commands and their rates, derived from a LipmMpcConfig "
                                    "(from_mpc_config; walk_command.hpp has the formulas)");
  lim.def(py::init<>());
  lim.def_static("from_mpc_config", &WalkCommandLimits::fromMpcConfig, py::arg("mpc"),
                 "The limits for the MPC's step limits and timing; ValueError naming the field if invalid");
#define POISE_RW(field, doc) lim.def_readwrite(#field, &WalkCommandLimits::field, doc)
  POISE_RW(step_duration, "T_s [s]");
  POISE_RW(step_width, "w [m]");
  POISE_RW(forward_reach, "σ L_max [m]");
  POISE_RW(inward_reach, "σ (w − w_min) [m]: how much narrower than w a periodic step may be");
  POISE_RW(outward_reach, "σ (w_max − w) [m]: how much wider");
  POISE_RW(max_forward_speed, "σ L_max / T_s [m/s] (also backward)");
  POISE_RW(max_lateral_speed, "σ min(w − w_min, w_max − w) / T_s [m/s]");
  POISE_RW(max_yaw_rate, "σ θ_max / T_s [rad/s] (or less: the turning gait's steps fit the bounds)");
  POISE_RW(max_forward_acceleration, "(σ_p − σ) L_max (e^{ωT_s} − 1) / T_s² [m/s²]");
  POISE_RW(max_lateral_acceleration, "(1 − σ) min(w − w_min, w_max − w) (e^{ωT_s} − 1) / T_s² [m/s²]");
  POISE_RW(max_yaw_acceleration, "max_yaw_rate / T_s [rad/s²]");
#undef POISE_RW
  lim.def("validate", &WalkCommandLimits::validate, "Raises ValueError naming the field, its value and the range");
  lim.def(
      "translation_box",
      [](const WalkCommandLimits& l, double step_yaw) {
        double f = 0.0, s = 0.0;
        l.translationBox(step_yaw, f, s);
        return py::make_tuple(f, s);
      },
      py::arg("step_yaw"),
      "(max |u_f|, max |u_l|) [m/s] of u = R(φ/2) v at the step yaw φ [rad] (negative: no room)");

  m.def(
      "saturate_walk_command",
      [](const WalkCommandLimits& l, const WalkCommand& c) {
        WalkCommand out;
        const std::uint32_t st = saturateWalkCommand(l, c, out);
        return py::make_tuple(out, st);
      },
      py::arg("limits"), py::arg("command"),
      "(the nearest reachable command, status bits): WalkCommandStatus.saturated if it moved, .invalid (zero) if "
      "a component is not finite");

  m.def(
      "walk_start_command",
      [](const WalkCommandLimits& l, const WalkCommand& c) {
        WalkCommand out;
        const std::uint32_t st = walkStartCommand(l, c, out);
        return py::make_tuple(out, st);
      },
      py::arg("limits"), py::arg("command"),
      "(the command a walk from rest starts with, status bits): saturated, each axis within one step of its "
      "acceleration from zero");

  py::class_<WalkCommandLimiter>(m, "WalkCommandLimiter",
                                 "The rate-limited, saturated walking command (RT-safe start / update / reset)")
      .def(py::init<const WalkCommandLimits&>(), py::arg("limits"))
      .def_property_readonly("limits", &WalkCommandLimiter::limits)
      .def("reset", &WalkCommandLimiter::reset, py::arg("applied") = WalkCommand{},
           "The applied command becomes `applied` (saturated; zero: at rest)")
      .def("start", &WalkCommandLimiter::start, py::arg("requested"),
           "From rest, one step (T_s) of the ramp toward `requested`: applied is the gait initiation's command. "
           "Returns the status bits")
      .def("update", &WalkCommandLimiter::update, py::arg("requested"), py::arg("dt"),
           "dt [s] later: applied moves toward the saturated request at the limits' rates. Returns the status bits")
      .def_property_readonly("applied", &WalkCommandLimiter::applied, "what the MPC should use now")
      .def_property_readonly("target", &WalkCommandLimiter::target, "the saturated request")
      .def_property_readonly("status", &WalkCommandLimiter::status, "status bits of the last start / update");
}

void expose_gait(py::module_& m) {
  m.def("smooth_ramp", &smoothRamp, py::arg("u"), "3u² − 2u³ of u clamped to [0, 1]: the contact force ramp's shape");

  py::class_<SwingTrajectoryConfig> scfg(m, "SwingTrajectoryConfig",
                                         "Swing-foot shape; validated by SwingTrajectory(config) / GaitScheduler(config)");
  scfg.def(py::init<>());
  defFields(scfg);
  scfg.def(
      "validate", [](const SwingTrajectoryConfig& c) { c.validate(); },
      "Raises ValueError naming the field, its value and the valid range");

  py::class_<SwingSample>(m, "SwingSample", "Swing reference at one instant (world frame, sole-frame origin)")
      .def(py::init<>())
      .def_readonly("p_foot", &SwingSample::p_foot_world, "[m]")
      .def_readonly("v_foot", &SwingSample::v_foot_world, "[m/s]")
      .def_readonly("a_foot", &SwingSample::a_foot_world, "[m/s²]")
      .def_readonly("yaw", &SwingSample::yaw_foot, "heading about world z [rad], unwrapped")
      .def_readonly("yaw_rate", &SwingSample::yaw_rate_foot, "[rad/s]")
      .def_readonly("yaw_acceleration", &SwingSample::yaw_acceleration_foot, "[rad/s²]");

  py::class_<SwingTrajectory>(m, "SwingTrajectory",
                              "Swing foot from lift-off to touchdown: quintic x/y/yaw, vertical quintics through the "
                              "apex, bounded late descent; C² re-targeting (RT-safe start/retarget/sample)")
      .def(py::init<const SwingTrajectoryConfig&>(), py::arg("config") = SwingTrajectoryConfig{})
      .def("start", &SwingTrajectory::start, py::arg("p_start"), py::arg("yaw_start"), py::arg("p_target"),
           py::arg("yaw_target"), py::arg("duration"),
           "Plans a swing of `duration` [s] from the lift-off pose (world [m], [rad]) to the target; False if refused")
      .def("retarget", &SwingTrajectory::retarget, py::arg("t"), py::arg("p_target"), py::arg("yaw_target"),
           "Moves the target at t [s] after lift-off keeping p, v, a continuous; False if refused")
      .def(
          "sample",
          [](const SwingTrajectory& self, double t) {
            SwingSample s;
            self.sample(t, s);
            return s;
          },
          py::arg("t"), "SwingSample at t [s] since lift-off (t > duration: the late descent)")
      .def_property_readonly("active", &SwingTrajectory::active)
      .def_property_readonly("duration", &SwingTrajectory::duration, "[s]")
      .def_property_readonly("apex_time", &SwingTrajectory::apexTime, "[s]")
      .def_property_readonly("apex_height", &SwingTrajectory::apexHeight, "world z of the apex [m]")
      .def_property_readonly("target", &SwingTrajectory::targetWorld, "[m]")
      .def_property_readonly("target_yaw", &SwingTrajectory::targetYaw, "[rad], unwrapped")
      .def_property_readonly("config", &SwingTrajectory::config);

  py::enum_<GaitPhase>(m, "GaitPhase", "Phase of the gait scheduler")
      .value("standing", GaitPhase::kStanding)
      .value("starting", GaitPhase::kStarting, "weight shift before the first lift-off")
      .value("single_support", GaitPhase::kSingleSupport)
      .value("double_support", GaitPhase::kDoubleSupport)
      .value("stopping", GaitPhase::kStopping, "the last double support");
  py::enum_<FootstepUpdate>(m, "FootstepUpdate", "Result of a footstep hand-off to the gait scheduler")
      .value("retargeted", FootstepUpdate::kRetargeted, "the swinging foot now goes there")
      .value("stored", FootstepUpdate::kStored, "used at the foot's next lift-off")
      .value("frozen", FootstepUpdate::kFrozen, "too close to touchdown: ignored")
      .value("invalid", FootstepUpdate::kInvalid, "non-finite input or stale/empty plan: ignored");

  py::class_<GaitSchedulerConfig> gcfg(m, "GaitSchedulerConfig",
                                       "Gait timing, contact force ramps, touchdown handling; validated by "
                                       "GaitScheduler(config)");
  gcfg.def(py::init<>());
  defFields(gcfg);
  gcfg.def("validate", &GaitSchedulerConfig::validate,
           "Raises ValueError naming the field, its value and the valid range");

  py::class_<GaitEvents>(m, "GaitEvents", "What happened this tick; `side` is the foot concerned")
      .def_readonly("walking_started", &GaitEvents::walking_started)
      .def_readonly("walking_stopped", &GaitEvents::walking_stopped)
      .def_readonly("liftoff", &GaitEvents::liftoff)
      .def_readonly("touchdown", &GaitEvents::touchdown)
      .def_readonly("early_touchdown", &GaitEvents::early_touchdown)
      .def_readonly("late_touchdown", &GaitEvents::late_touchdown)
      .def_readonly("touchdown_timeout", &GaitEvents::touchdown_timeout)
      .def_readonly("side", &GaitEvents::side);

  py::class_<FootGaitState>(m, "FootGaitState", "One foot's contact, force ramp and reference")
      .def_readonly("in_contact", &FootGaitState::in_contact, "the WBC's contact constraint is on")
      .def_readonly("swinging", &FootGaitState::swinging)
      .def_readonly("contact_detected", &FootGaitState::contact_detected, "the F/T detector's state")
      .def_readonly("force_scale", &FootGaitState::force_scale, "ramp factor in [0, 1]")
      .def_readonly("normal_force_max", &FootGaitState::normal_force_max, "force_scale · full_normal_force [N]")
      .def_readonly("reference", &FootGaitState::reference, "SwingSample (held support pose when in contact)");

  py::class_<GaitOutput>(m, "GaitOutput", "One tick of the gait scheduler; feet = [left, right]")
      .def_readonly("phase", &GaitOutput::phase)
      .def_readonly("stance_side", &GaitOutput::stance_side)
      .def_readonly("swing_side", &GaitOutput::swing_side)
      .def_readonly("time_in_phase", &GaitOutput::time_in_phase, "[s]")
      .def_readonly("phase_duration", &GaitOutput::phase_duration, "planned [s]")
      .def_readonly("touchdown_advance", &GaitOutput::touchdown_advance,
                    "double support after an on-schedule touchdown: how long before T_ss it came [s]")
      .def_readonly("time_to_liftoff", &GaitOutput::time_to_liftoff, "[s]")
      .def_readonly("time_to_touchdown", &GaitOutput::time_to_touchdown, "[s]")
      .def_readonly("step_index", &GaitOutput::step_index, "touchdowns since the walk started")
      .def_readonly("touchdown_late", &GaitOutput::touchdown_late)
      .def_readonly("touchdown_overdue", &GaitOutput::touchdown_overdue)
      .def_readonly("stop_pending", &GaitOutput::stop_pending)
      .def_readonly("events", &GaitOutput::events)
      .def_readonly("feet", &GaitOutput::feet, "[left, right] FootGaitState");

  py::class_<GaitScheduler>(m, "GaitScheduler",
                            "Walking phase machine at 1 kHz: contact switching with force ramps, F/T touchdown "
                            "detection (early/late), swing references (RT-safe update)")
      .def(py::init<const GaitSchedulerConfig&>(), py::arg("config") = GaitSchedulerConfig{})
      .def("reset", &GaitScheduler::reset, py::arg("p_left"), py::arg("yaw_left"), py::arg("p_right"),
           py::arg("yaw_right"), "Standing on both feet at these sole poses (world [m], [rad])")
      .def("request_start", &GaitScheduler::requestStart, py::arg("first_swing"))
      .def("request_stop", &GaitScheduler::requestStop, "End in double support at the next touchdown")
      .def("set_footstep_target", &GaitScheduler::setFootstepTarget, py::arg("side"), py::arg("p_target"),
           py::arg("yaw_target"), "The footstep that foot lands on next (world [m], [rad]) → FootstepUpdate")
      .def("apply_plan", &GaitScheduler::applyPlan, py::arg("plan"), py::arg("z_ground") = 0.0,
           "The LipmPlan's first footstep at ground height z_ground [m] → FootstepUpdate")
      .def("set_step_timing", &GaitScheduler::setStepTiming, py::arg("single_support"), py::arg("double_support"),
           "T_ss, T_ds [s] for phases starting later; False if out of range")
      .def(
          "update",
          [](GaitScheduler& self, const Vec2& normal_force, double dt,
             const std::optional<Eigen::Matrix<double, 2, 3>>& p_foot, const std::optional<Vec2>& yaw_foot) {
            GaitInput in;
            in.dt = dt;
            in.normal_force = {normal_force[0], normal_force[1]};
            if (p_foot) {
              in.foot_pose_valid = true;
              in.p_foot_world = {p_foot->row(0).transpose(), p_foot->row(1).transpose()};
              if (yaw_foot) in.yaw_foot = {(*yaw_foot)[0], (*yaw_foot)[1]};
            }
            GaitOutput out;
            self.update(in, out);
            return out;
          },
          py::arg("normal_force"), py::arg("dt") = 0.001, py::arg("p_foot") = py::none(),
          py::arg("yaw_foot") = py::none(),
          "One tick: F/T normal forces [left, right] [N], dt [s], optionally the measured sole positions "
          "(2 × 3, world [m]) and yaws [rad]. Returns the GaitOutput.")
      .def_property_readonly("phase", &GaitScheduler::phase)
      .def_property_readonly("swing_trajectory", &GaitScheduler::swingTrajectory)
      .def_property_readonly("single_support_duration", &GaitScheduler::singleSupportDuration, "[s]")
      .def_property_readonly("double_support_duration", &GaitScheduler::doubleSupportDuration, "[s]")
      .def_property_readonly("config", &GaitScheduler::config);
}

}  // namespace

}  // namespace poise::bindings
