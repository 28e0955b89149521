// poise._core — the composed controller (BalanceController) and its C++
// closed loop with the simulated robot (ClosedLoopSimulation). run() releases
// the GIL: the whole simulation runs in C++.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "fields_binding.hpp"
#include "poise/control/balance/balance_controller.hpp"
#include "poise/sim/closed_loop.hpp"

namespace py = pybind11;

namespace poise::bindings {

void expose_balance(py::module_& m) {
  py::class_<MomentumCoordinationConfig> momentum(m, "MomentumCoordinationConfig",
                                                  "Three-stage momentum coordination (Parallel Ankle Kinematics and Momentum Coordination §3.3)");
  momentum.def(py::init<>());
  defFields(momentum);
  momentum.def("validate", &MomentumCoordinationConfig::validate);

  py::class_<MomentumCoordinationState>(m, "MomentumCoordinationState", "What momentum coordination computed this tick")
      .def_readonly("p_virtual_foot", &MomentumCoordinationState::p_virtual_foot, "[m] world")
      .def_readonly("tau_v", &MomentumCoordinationState::tau_v, "dynamic ankle torque at o [N·m] (virtual foot axes)")
      .def_readonly("tau_static", &MomentumCoordinationState::tau_static, "[N·m]")
      .def_readonly("tau_ankle", &MomentumCoordinationState::tau_ankle, "[N·m]")
      .def_readonly("tau_hip", &MomentumCoordinationState::tau_hip, "[N·m]")
      .def_readonly("threshold_lo", &MomentumCoordinationState::threshold_lo, "[N·m]")
      .def_readonly("threshold_hi", &MomentumCoordinationState::threshold_hi, "[N·m]")
      .def_readonly("l_dot_ref", &MomentumCoordinationState::l_dot_ref, "[N·m] world")
      .def_readonly("l_ref", &MomentumCoordinationState::l_ref, "[kg·m²/s] world")
      .def_readonly("joint_velocity", &MomentumCoordinationState::joint_velocity, "stage-3 ẋ_a [rad/s]")
      .def_readonly("hip_strategy", &MomentumCoordinationState::hip_strategy)
      .def_readonly("qp_ok", &MomentumCoordinationState::qp_ok)
      .def_readonly("qp_failures", &MomentumCoordinationState::qp_failures);

  py::class_<MomentumCoordination>(m, "MomentumCoordination", "Stages 1–3 of momentum coordination (RT-safe update)")
      .def(py::init<const RobotModel&, const MomentumCoordinationConfig&, const WbcConfig&>(), py::arg("model"),
           py::arg("config"), py::arg("wbc"), py::keep_alive<1, 2>())
      .def_property_readonly("selected_joints", &MomentumCoordination::selectedJoints)
      .def("update",
           [](MomentumCoordination& self, const FloatingBaseDynamics& dyn, const VecX& v, WbcReferences& ref) {
             self.update(dyn, v, ref);
             return self.state();
           },
           py::arg("dyn"), py::arg("v"), py::arg("references"),
           "Runs the three stages; edits references.l_dot_com / v_posture in place; returns the state");

  py::class_<PushRecoveryConfig> push(m, "PushRecoveryConfig",
                                      "standing push recovery: the hip strategy's WBC weights while the capture point "
                                      "is at the support polygon's edge");
  push.def(py::init<>());
  defFields(push);
  push.def("validate", &PushRecoveryConfig::validate);

  py::class_<AdmittanceConfig> adm(m, "AdmittanceConfig",
                                   "torque through a position servo (Foot Tilting §II-D, eq. 9): the gains K_s, K_d, "
                                   "B_d as multiples of each servo's stiffness");
  adm.def(py::init<>());
  defFields(adm);
  adm.def("validate", &AdmittanceConfig::validate);

  py::class_<EmbeddedMotionConfig> emc(m, "EmbeddedMotionConfig",
                                       "position drives: the kinematic whole-body controller with the embedded-motion "
                                       "CoM Jacobian (MAHRU-R §III), its CoM/ZMP, swing-foot and posture gains");
  emc.def(py::init<>());
  defFields(emc);
  emc.def("validate", &EmbeddedMotionConfig::validate);

  py::class_<PostureWaveConfig> pw(m, "PostureWaveConfig",
                                   "a joint motion over the posture references (an arm's greeting wave): each joint "
                                   "ramps to its offset and oscillates about it");
  pw.def(py::init<>());
  defFields(pw);
  pw.def("validate", &PostureWaveConfig::validate);

  py::class_<VibrationDampingConfig> vd(m, "VibrationDampingConfig",
                                       "position drives: each loaded ankle's servo reference moved by the base's "
                                       "sway rate, Δq = s g aᵀω (MAHRU-R §IV-A's damping controller)");
  vd.def(py::init<>());
  defFields(vd);
  vd.def("validate", &VibrationDampingConfig::validate);

  py::class_<AdmittanceTorqueTracking>(m, "AdmittanceTorqueTracking",
                                       "eq. 9 per actuator: θ_d += (τ_d − τ + B_d/K_s τ̇) / (K_d + B_d/T) (RT-safe)")
      .def(py::init<const AdmittanceConfig&, const VecX&, const VecX&, const VecX&, double>(), py::arg("config"),
           py::arg("servo_kp"), py::arg("servo_kd"), py::arg("effort_limit"), py::arg("dt"))
      .def("reset", &AdmittanceTorqueTracking::reset)
      .def(
          "update",
          [](AdmittanceTorqueTracking& a, const VecX& tau_d, const VecX& tau, const VecX& q, const VecX& qd) {
            VecX pos(a.size());
            a.update(tau_d, tau, q, qd, pos);
            return pos;
          },
          py::arg("tau_desired"), py::arg("tau_measured"), py::arg("theta"), py::arg("theta_dot"),
          "→ the position reference [rad] (the servo's rate reference is zero)")
      .def(
          "servo_torque",
          [](const AdmittanceTorqueTracking& a, const VecX& q, const VecX& qd) {
            VecX t(a.size());
            a.servoTorque(q, qd, t);
            return t;
          },
          py::arg("theta"), py::arg("theta_dot"), "the servo's torque for the last reference [N·m]")
      .def_property_readonly("stiffness", [](const AdmittanceTorqueTracking& a) {
        VecX v(a.size()); for (int i = 0; i < a.size(); ++i) v[i] = a.stiffness(i); return v; }, "K_s [N·m/rad]")
      .def_property_readonly("desired_stiffness", [](const AdmittanceTorqueTracking& a) {
        VecX v(a.size()); for (int i = 0; i < a.size(); ++i) v[i] = a.desiredStiffness(i); return v; }, "K_d [N·m/rad]")
      .def_property_readonly("damping", [](const AdmittanceTorqueTracking& a) {
        VecX v(a.size()); for (int i = 0; i < a.size(); ++i) v[i] = a.damping(i); return v; }, "B_d [N·m·s/rad]");

  py::class_<FootTiltConfig> tilt(m, "FootTiltConfig",
                                  "standing push recovery by active foot tilting: the trigger, the virtual stoppers "
                                  "and the variable CoM impedance (foot_tilt_recovery.hpp)");
  tilt.def(py::init<>());
  defFields(tilt);
  tilt.def("validate", &FootTiltConfig::validate);

  py::class_<TorsoAttitudeConfig> attitude(m, "TorsoAttitudeConfig",
                                           "Upper-body attitude law (Foot Tilting §III-C): ω_d = K_p e − K_d ω_t + K_i ∫e, "
                                           "R_d ← exp(ω_d T) R_d, the WBC torso task's reference");
  attitude.def(py::init<>());
  defFields(attitude);
  attitude.def("validate", &TorsoAttitudeConfig::validate);
  attitude.def("effective_ki", &TorsoAttitudeConfig::effectiveKi, py::arg("kinematic_controller"),
               py::arg("vibration_damping") = false,
               "K_i in effect [1/s²]: ki, or for ki < 0 K_p²/(4 (1 + K_d)) with the kinematic controller without the vibration "
               "damping, else 0");

  py::class_<TorsoAttitude>(m, "TorsoAttitude", "The attitude law on its own (RT-safe update)")
      .def(py::init<const TorsoAttitudeConfig&, bool, bool>(), py::arg("config"), py::arg("kinematic_controller") = false,
           py::arg("vibration_damping") = false)
      .def_property_readonly("config", &TorsoAttitude::config, "the config in effect (K_i resolved)")
      .def("reset", &TorsoAttitude::reset, py::arg("R_world_torso_ref"))
      .def("update", &TorsoAttitude::update, py::arg("R_world_torso"), py::arg("omega_torso_world"), py::arg("dt"))
      .def_property_readonly("desired", &TorsoAttitude::desired, "R_d (world)")
      .def_property_readonly("desired_rate", &TorsoAttitude::desiredRate, "ω_d [rad/s] (world)")
      .def_property_readonly("error", &TorsoAttitude::error, "e = log(R_ref R_tᵀ) [rad] (world)");

  py::class_<gmc::GmcPdConfig> gmc_pd(m, "GmcPdConfig",
                                      "Global Motion Control's PD law on the global state (eqs. 2-4): a frequency "
                                      "(a multiple of sqrt(g/h)) and a damping ratio per part");
  gmc_pd.def(py::init<>());
  defFields(gmc_pd);
  gmc_pd.def("validate", &gmc::GmcPdConfig::validate);
  py::class_<gmc::GmcPotentialConfig> gmc_potential(m, "GmcPotentialConfig",
                                                    "the control potentials V_GS + V_SB and their minimisation");
  gmc_potential.def(py::init<>());
  defFields(gmc_potential);
  gmc_potential.def("validate", &gmc::GmcPotentialConfig::validate);
  py::class_<gmc::GmcConfig> gmc_config(m, "GmcConfig",
                                        "Global Motion Control as the source of the WBC's CoM acceleration and "
                                        "angular-momentum rate");
  gmc_config.def(py::init<>());
  defFields(gmc_config);
  gmc_config.def("validate", &gmc::GmcConfig::validate);
  py::class_<gmc::SupportBasePlannerConfig> sbp(m, "SupportBasePlannerConfig",
                                                "ground-phase support-base planning (GMC §IV-A): where and when the "
                                                "swing foot lands");
  sbp.def(py::init<>());
  defFields(sbp);
  sbp.def("validate", &gmc::SupportBasePlannerConfig::validate);
  py::class_<RecoveryStepConfig> rsc(m, "RecoveryStepConfig",
                                     "standing: a recovery step when the capture point leaves the support polygon");
  rsc.def(py::init<>());
  defFields(rsc);
  rsc.def("validate", &RecoveryStepConfig::validate);
  py::class_<gmc::SupportBasePlan>(m, "SupportBasePlan", "a tick's swing target (world)")
      .def_readonly("valid", &gmc::SupportBasePlan::valid)
      .def_readonly("virtual_zmp", &gmc::SupportBasePlan::virtual_zmp, "the virtual ZMP at the touchdown [m]")
      .def_readonly("cm_touchdown", &gmc::SupportBasePlan::cm_touchdown, "the predicted CM at the touchdown [m]")
      .def_readonly("capture_point_touchdown", &gmc::SupportBasePlan::capture_point_touchdown,
                    "the predicted capture point at the touchdown [m]")
      .def_readonly("target_zmp_point", &gmc::SupportBasePlan::target_zmp_point, "the swing foot's ZMP point [m]")
      .def_readonly("target_sole", &gmc::SupportBasePlan::target_sole, "the swing sole frame's origin [m]")
      .def_readonly("reach_limited", &gmc::SupportBasePlan::reach_limited, "the wanted target was out of reach");
  py::class_<RecoveryStepState>(m, "RecoveryStepState", "standing's recovery step in the last tick")
      .def_readonly("active", &RecoveryStepState::active)
      .def_readonly("phase", &RecoveryStepState::phase)
      .def_readonly("swing_side", &RecoveryStepState::swing_side)
      .def_readonly("touchdown_time", &RecoveryStepState::touchdown_time, "the planned swing [s]")
      .def_readonly("plan", &RecoveryStepState::plan)
      .def_readonly("steps", &RecoveryStepState::steps, "steps taken since activate()")
      .def_readonly("refused", &RecoveryStepState::refused,
                    "ticks since activate() a step was wanted but could not catch the fall");
  py::enum_<gmc::GmcStatus>(m, "GmcStatus")
      .value("ok", gmc::GmcStatus::kOk)
      .value("no_support_base", gmc::GmcStatus::kNoSupportBase)
      .value("degraded", gmc::GmcStatus::kDegraded)
      .value("fallback", gmc::GmcStatus::kFallback);
  py::class_<gmc::GmcTick>(m, "GmcTick", "what Global Motion Control computed in a tick (world axes, about the CM)")
      .def_readonly("status", &gmc::GmcTick::status)
      .def_readonly("desired", &gmc::GmcTick::desired, "f_des = (tau, F) of the PD law [N·m, N]")
      .def_readonly("forcing", &gmc::GmcTick::forcing, "the final forcing (tau, F) = argmin V_GS + V_SB [N·m, N]")
      .def_readonly("zmp", &gmc::GmcTick::zmp, "the final forcing's ZMP (eq. 12) [m]")
      .def_readonly("excursion", &gmc::GmcTick::excursion, "the whole-body angular excursion theta [rad]")
      .def_readonly("omega", &gmc::GmcTick::omega, "omega = I^-1 L [rad/s]")
      .def_readonly("iterations", &gmc::GmcTick::iterations);

  py::class_<BalanceControllerConfig> controller(m, "BalanceControllerConfig",
                                                 "Configuration of the composed 1 kHz controller");
  controller.def(py::init<>())
      .def_readwrite("actuator_names", &BalanceControllerConfig::actuator_names,
                     "bus/simulator actuator order (from the robot, not configurable)")
      .def_readwrite("ankle_geometry", &BalanceControllerConfig::ankle_geometry,
                     "[left, right] AnkleGeometry (from the robot, not configurable)")
      .def_readwrite("drive", &BalanceControllerConfig::drive, "ActuatorDrive (from the robot, not configurable)")
      .def_readwrite("servo_kp", &BalanceControllerConfig::servo_kp,
                     "drive = position: each actuator's servo stiffness [N·m/rad] (from the robot)")
      .def_readwrite("servo_kd", &BalanceControllerConfig::servo_kd,
                     "drive = position: each actuator's servo damping [N·m·s/rad] (from the robot)")
      .def_readwrite("ft_sensor_height", &BalanceControllerConfig::ft_sensor_height,
                     "the F/T sensor's origin above its sole frame [m] (from the robot)")
      .def_readwrite("transmission_stiffness", &BalanceControllerConfig::transmission_stiffness,
                     "flexible transmissions: each actuator's spring [N·m/rad], 0 rigid; empty: all rigid (from "
                     "the robot)");
  defFields(controller);
  controller.def("validate", &BalanceControllerConfig::validate);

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
      .def_property_readonly("estimator", &BalanceController::estimator, py::return_value_policy::reference_internal,
                             "the controller's BaseStateEkf (read it between ticks)")
      .def_property_readonly("torso_attitude", &BalanceController::torsoAttitude,
                             py::return_value_policy::reference_internal,
                             "the torso attitude law in effect (its config has the K_i the controller resolved)")
      .def_property_readonly("momentum_state", [](const BalanceController& c) { return c.telemetry().momentum; },
                             "momentum coordination's stages of the last tick")
      .def_property_readonly("wbc_config", [](const BalanceController& c) { return c.wbcConfig(); },
                             "the WbcConfig the controller runs its QP with (momentum coordination's or GMC's weights)")
      .def_property_readonly("gmc_tick", [](const BalanceController& c) { return c.telemetry().gmc; },
                             "Global Motion Control's last tick (gmc.enabled; else its default, status fallback)")
      .def_property_readonly("recovery_step", [](const BalanceController& c) { return c.telemetry().recovery_step; },
                             "standing's recovery step in the last tick (recovery_step.enabled)")
      .def_property_readonly("push_recovery_level",
                             [](const BalanceController& c) { return c.telemetry().push_recovery_level; },
                             "push recovery's level of the last tick (0: the standing weights, 1: the hip strategy's)")
      .def_property_readonly("foot_tilt_edge", [](const BalanceController& c) { return c.telemetry().foot_tilt_edge; },
                             "the SoleEdge both feet pivot on in the last tick (none: flat)")
      .def_property_readonly("foot_tilt", [](const BalanceController& c) { return c.telemetry().foot_tilt; },
                             "each foot's tilt toward that edge [rad]")
      .def("activate", &BalanceController::activate, py::arg("frame"))
      .def("set_com_excitation", &BalanceController::setComExcitation, py::arg("offset"),
           py::arg("velocity") = Vec3(Vec3::Zero()), py::arg("acceleration") = Vec3(Vec3::Zero()),
           "an offset [m] (with its rate [m/s] and acceleration [m/s²]) added to the CoM reference every tick, "
           "world (identification); False if not finite")
      .def("set_excitation", &BalanceController::setExcitation, py::arg("torque"),
           "an actuator-space torque [N·m] added to the WBC's every tick (identification); False if mis-sized")
      .def_property_readonly("actuator_torque_desired",
                             [](const BalanceController& c) { return c.telemetry().actuator_torque_desired; },
                             "the last tick's actuator torques τ_d (WBC + excitation) [N·m]")
      .def_property_readonly("actuator_torque_measured",
                             [](const BalanceController& c) { return c.telemetry().actuator_torque_measured; },
                             "position drives: the torque the admittance measured [N·m] (F/T at a loaded foot's "
                             "ankle, the servo's law elsewhere); torque drives: zeros")
      .def(
          "set_reference_source",
          [](BalanceController& c, WalkingReference* w) { c.setReferenceSource(w); }, py::arg("walking"),
          py::keep_alive<1, 2>(),
          "Attach a WalkingReference (None: detach) that writes the WBC references every tick")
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
      .def_property_readonly(
          "stage_us_median",
          [](const ClosedLoopSummary& s) {
            py::dict d;
            for (int i = 0; i < ClosedLoopLog::kStages; ++i)
              d[ClosedLoopLog::kStageNames[i]] = s.stage_us_median[static_cast<std::size_t>(i)];
            return d;
          },
          "median compute time of each stage [µs]: the controller's (estimator, dynamics, momentum, wbc, "
          "indicators; wbc = wbc_assemble + wbc_qp_update + wbc_qp_solve) and the simulator's step (sim_step)")
      .def_readonly("qp_failures", &ClosedLoopSummary::qp_failures)
      .def_readonly("estimator_slips", &ClosedLoopSummary::estimator_slips,
                    "EKF foot updates gated out as slips (NIS > slip_gate_nis) and re-anchored")
      .def_readonly("estimator_touchdowns", &ClosedLoopSummary::estimator_touchdowns,
                    "touchdowns the EKF's F/T contact detector saw")
      .def_readonly("qp_relaxed_solves", &ClosedLoopSummary::qp_relaxed_solves,
                    "WBC ticks solved with the joint-limit rows relaxed (WbcStatus.relaxed_limits)")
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
      .def("set_settle_hold", &ClosedLoopSimulation::setSettleHold, py::arg("kp"), py::arg("kd"),
           py::arg("torque") = VecX(),
           "The hold of the nominal stance while the contacts settle, per actuator: PD [N·m/rad], [N·m·s/rad] "
           "and feed-forward torque [N·m] (default: a PD at settle_bandwidth on each joint's inertia)")
      .def_property_readonly_static("settle_bandwidth",
                                    [](py::object) { return ClosedLoopSimulation::kSettleBandwidth; }, "[rad/s]")
      .def("run", &ClosedLoopSimulation::run, py::arg("duration"), py::arg("pushes") = std::vector<Push>{},
           py::arg("log") = nullptr, py::call_guard<py::gil_scoped_release>())
      .def("begin", &ClosedLoopSimulation::begin, py::arg("max_duration"), py::arg("pushes") = std::vector<Push>{},
           py::arg("log") = nullptr, py::keep_alive<1, 4>(), py::call_guard<py::gil_scoped_release>(),
           "Settle, activate, size the log for max_duration [s]; False if the controller did not activate")
      .def("advance", &ClosedLoopSimulation::advance, py::arg("seconds"), py::call_guard<py::gil_scoped_release>(),
           "Run `seconds` more of the same run (stops at a fall); returns the simulated time [s]")
      .def("summary", &ClosedLoopSimulation::summary, "statistics so far")
      .def_property_readonly("finished", &ClosedLoopSimulation::finished)
      .def_property_readonly("fell", &ClosedLoopSimulation::fell)
      .def_property_readonly("time", &ClosedLoopSimulation::time, "simulated time since begin() [s]")
      .def(
          "set_walking_reference",
          [](ClosedLoopSimulation& s, const WalkingReference* w) { s.setWalkingReference(w); }, py::arg("walking"),
          py::keep_alive<1, 2>(), "log this WalkingReference's zmp_ref and gait rows");
}

}  // namespace poise::bindings
