// poise._core — the whole-body QP (WbcConfig, WbcReferences, WholeBodyQp).
// Thin: configuration structs are plain read/write attributes; solve()
// releases the GIL.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>

#include "fields_binding.hpp"
#include "poise/control/wbc/whole_body_qp.hpp"

namespace py = pybind11;

namespace poise::bindings {

void expose_control(py::module_& m) {
  py::enum_<AnkleKind>(m, "AnkleKind", "How an ankle's two joints are driven")
      .value("parallel", AnkleKind::kParallel, "two motors through a closed linkage, limited per motor")
      .value("serial", AnkleKind::kSerial, "the pitch and roll joints actuated directly");
  py::enum_<SoleEdge>(m, "SoleEdge", "The sole edge a tilting foot pivots on")
      .value("none", SoleEdge::kNone, "flat")
      .value("toe", SoleEdge::kToe, "the front edge")
      .value("heel", SoleEdge::kHeel, "the back edge");
  py::class_<WbcAnkle> ankle(m, "WbcAnkle", "An ankle seen by the WBC: its serial-equivalent joints and, if parallel, motor limit");
  ankle.def(py::init([](std::string roll, std::string pitch, double tmax, AnkleKind kind) {
              return WbcAnkle{roll, pitch, tmax, kind};
            }),
            py::arg("roll_joint") = "", py::arg("pitch_joint") = "", py::arg("motor_torque_max") = 60.0,
            py::arg("kind") = AnkleKind::kParallel);
  defFields(ankle);
  py::class_<WbcKneeGuard> knee(m, "WbcKneeGuard", "Knee non-singularity: L_leg ≤ λ (thigh + shank)");
  knee.def(py::init([](std::string knee, double l1, double l2, double flex0) { return WbcKneeGuard{knee, l1, l2, flex0}; }),
           py::arg("knee_joint") = "", py::arg("thigh_length") = 0.36, py::arg("shank_length") = 0.36,
           py::arg("flexion_at_zero") = 0.0);
  defFields(knee);
  py::class_<WbcSole> sole(m, "WbcSole", "Sole rectangle around the sole frame [m]");
  sole.def(py::init<>());
  defFields(sole);

  py::enum_<WbcSolver>(m, "WbcSolver", "What solves the WBC's reduced problem each tick")
      .value("qp", WbcSolver::kQp, "ProxQP: the limits are hard inequalities")
      .value("jerk", WbcSolver::kJerk, "the analytic jerk-level solution: the limits are penalty potentials");
  py::class_<gmc::JerkLevelConfig> jerk(m, "JerkLevelConfig",
                                        "The jerk-level solve of the WBC's problem (WbcConfig.solver = jerk): the "
                                        "limits' penalty weight, the Newton passes, the jerk cost");
  jerk.def(py::init<>());
  defFields(jerk);
  jerk.def("validate", &gmc::JerkLevelConfig::validate);

  py::class_<WbcConfig> cfg(m, "WbcConfig", "Weights, gains, contact model, limits of the WBC QP (validated at construction)");
  cfg.def(py::init<>());
  defFields(cfg);
  cfg.def("validate", &WbcConfig::validate, "raises ValueError naming the field, value and valid range");

  py::class_<WbcReferences>(m, "WbcReferences", "What the balance layer asks of the WBC this tick (world frame)")
      .def(py::init<>())
      .def_readwrite("p_com", &WbcReferences::p_com)
      .def_readwrite("v_com", &WbcReferences::v_com)
      .def_readwrite("a_com", &WbcReferences::a_com)
      .def_readwrite("R_torso", &WbcReferences::R_torso)
      .def_readwrite("omega_torso", &WbcReferences::omega_torso)
      .def_readwrite("omega_dot_torso", &WbcReferences::omega_dot_torso)
      .def_readwrite("l_dot_com", &WbcReferences::l_dot_com, "reference centroidal angular-momentum rate [N·m]")
      .def_readwrite("q_posture", &WbcReferences::q_posture, "joint posture reference (nv − 6)")
      .def_readwrite("v_posture", &WbcReferences::v_posture, "joint velocity reference (nv − 6) [rad/s]; empty → zero")
      .def_readwrite("in_contact", &WbcReferences::in_contact)
      .def_readwrite("normal_force_scale", &WbcReferences::normal_force_scale)
      .def_readwrite("tilt_edge", &WbcReferences::tilt_edge, "per foot in contact: the SoleEdge it pivots on (foot_tilting)")
      .def_readwrite("tilt_acceleration_ref", &WbcReferences::tilt_acceleration_ref,
                     "per tilting foot: the tilt task's pitch acceleration about its edge [rad/s²]")
      .def_readwrite("p_foot", &WbcReferences::p_foot)
      .def_readwrite("R_foot", &WbcReferences::R_foot)
      .def_readwrite("v_foot", &WbcReferences::v_foot)
      .def_readwrite("a_foot", &WbcReferences::a_foot)
      .def_readwrite("com_weight_scale", &WbcReferences::com_weight_scale, "this tick's factor on w_com (≥ 0)")
      .def_readwrite("torso_weight_scale", &WbcReferences::torso_weight_scale, "this tick's factor on w_torso (≥ 0)")
      .def_readwrite("angular_momentum_weight_scale", &WbcReferences::angular_momentum_weight_scale,
                     "this tick's factor on the angular-momentum task's weight (≥ 0)")
      .def_readwrite("angular_momentum_held_axis", &WbcReferences::angular_momentum_held_axis,
                     "unit world axis whose angular-momentum row is held apart: weight × "
                     "angular_momentum_held_weight_scale, target l̇_ref − angular_momentum_held_damping · L; zero: none")
      .def_readwrite("angular_momentum_held_weight_scale", &WbcReferences::angular_momentum_held_weight_scale,
                     "this tick's factor on the angular-momentum row about angular_momentum_held_axis (≥ 0)")
      .def_readwrite("angular_momentum_held_damping", &WbcReferences::angular_momentum_held_damping,
                     "[1/s] damping of the angular momentum about angular_momentum_held_axis (≥ 0)")
      .def_readwrite("posture_weight_scale", &WbcReferences::posture_weight_scale,
                     "this tick's factor on w_posture for the legs' joints (≥ 0)")
      .def_readwrite("waist_posture_weight_scale", &WbcReferences::waist_posture_weight_scale,
                     "this tick's factor on w_posture for the waist (the joints between the base and the torso frame, ≥ 0)")
      .def_readwrite("com_kp_scale", &WbcReferences::com_kp_scale,
                     "this tick's 3 × 3 factor on kp_com, world axes (identity: the configured gain)")
      .def_readwrite("com_kd_scale", &WbcReferences::com_kd_scale,
                     "this tick's 3 × 3 factor on kd_com, world axes (identity: the configured gain)");

  py::enum_<WbcStatus>(m, "WbcStatus")
      .value("ok", WbcStatus::kOk)
      .value("fallback", WbcStatus::kFallback)
      .value("not_initialized", WbcStatus::kNotInitialized)
      .value("relaxed_limits", WbcStatus::kRelaxedLimits);

  py::class_<WbcOutput>(m, "WbcOutput", "Result of one WBC tick")
      .def(py::init<>())
      .def_readonly("v_dot", &WbcOutput::v_dot)
      .def_readonly("tau", &WbcOutput::tau, "joint torques (serial-equivalent ankle) [N·m]")
      .def_readonly("wrench", &WbcOutput::wrench, "contact wrenches [f; τ], world axes at the sole frames")
      .def_readonly("ankle_motor_torque", &WbcOutput::ankle_motor_torque, "J_aᵀ [τ_roll; τ_pitch] per foot [N·m]")
      .def_readonly("tilt_acceleration", &WbcOutput::tilt_acceleration,
                    "each tilting foot's pitch acceleration about its edge [rad/s²] (0: flat)")
      .def_readonly("status", &WbcOutput::status)
      .def_readonly("iterations", &WbcOutput::iterations, "ProxQP's iterations, or the jerk-level solve's passes")
      .def_readonly("limit_violations", &WbcOutput::limit_violations,
                    "solver jerk: limit rows outside their bounds at the solution (their penalties acting)")
      .def_readonly("limit_violation_max", &WbcOutput::limit_violation_max,
                    "solver jerk: the largest excess over a bound, in the row's units (N, N·m or rad/s²)")
      .def_readonly("failures", &WbcOutput::failures)
      .def_readonly("relaxed_solves", &WbcOutput::relaxed_solves);

  py::class_<WholeBodyQp>(m, "WholeBodyQp", "The 1 kHz whole-body QP (ProxQP dense, sized once, warm-started)")
      .def(py::init<const RobotModel&, const WbcConfig&>(), py::arg("model"), py::arg("config"), py::keep_alive<1, 2>())
      .def_property_readonly("num_variables", &WholeBodyQp::numVariables)
      .def_property_readonly("num_inequalities", &WholeBodyQp::numInequalities)
      .def_property_readonly("joint_lower_bound", &WholeBodyQp::jointLowerBound)
      .def_property_readonly("joint_upper_bound", &WholeBodyQp::jointUpperBound)
      .def(
          "solve",
          [](WholeBodyQp& wbc, const FloatingBaseDynamics& dyn, const VecX& q, const VecX& v, const WbcReferences& ref,
             const std::array<Mat2, 2>& ankle_jacobian, WbcOutput& out) {
            const auto& model = dyn.model();
            if (q.size() != model.nq() || v.size() != model.nv())
              throw py::value_error("WholeBodyQp.solve: q must have nq = " + std::to_string(model.nq()) +
                                    " and v nv = " + std::to_string(model.nv()) + " entries");
            py::gil_scoped_release release;
            return wbc.solve(dyn, q, v, ref, ankle_jacobian, out);
          },
          py::arg("dynamics"), py::arg("q"), py::arg("v"), py::arg("references"), py::arg("ankle_jacobians"),
          py::arg("output"),
          "One tick: dynamics updated at (q, v); ankle_jacobians = [J_a left, J_a right] (q̇ = J_a θ̇). "
          "Writes `output`, returns its status.");
}

}  // namespace poise::bindings
