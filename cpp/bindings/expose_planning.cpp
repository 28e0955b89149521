// poise._core — the LIPM footstep MPC (LipmMpcConfig, LipmMpc, LipmPlan) and
// the LIPM's exact discretization. Thin: the config is plain attributes
// (validated by the LipmMpc constructor: ValueError naming the field); solve()
// releases the GIL and returns a copy of the plan, whose arrays are numpy.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "poise/planning/lipm_mpc.hpp"

namespace py = pybind11;

namespace poise::bindings {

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
      .value("boundary", VelocityCost::kBoundary, "ċ at the end of each step (seed 000's literal reading)");
  py::enum_<LipmMpcStatus>(m, "LipmMpcStatus")
      .value("solved", LipmMpcStatus::kSolved)
      .value("not_converged", LipmMpcStatus::kNotConverged, "plan = nominal footsteps projected onto the reachable set")
      .value("invalid_input", LipmMpcStatus::kInvalidInput, "non-finite input: the previous plan is kept");

  py::class_<LipmMpcConfig> cfg(m, "LipmMpcConfig",
                                "LIPM footstep MPC parameters (seed 000 §4.1 defaults, max_step_length 0.25 m so that "
                                "0.48 m/s is reachable); validated by LipmMpc(config)");
  cfg.def(py::init<>());
#define POISE_RW(field, doc) cfg.def_readwrite(#field, &LipmMpcConfig::field, doc)
  POISE_RW(gravity, "g [m/s²]");
  POISE_RW(z_com, "CoM height [m]");
  POISE_RW(horizon_steps, "N");
  POISE_RW(step_duration, "T_s [s]");
  POISE_RW(q_velocity, "Q: CoM velocity tracking weight");
  POISE_RW(r_zmp, "R: footstep (ZMP) reference weight");
  POISE_RW(max_step_length, "L_max [m]: |forward step| in the previous foot's frame");
  POISE_RW(step_width, "w [m]: nominal lateral distance between the feet");
  POISE_RW(min_step_width, "w_min [m]");
  POISE_RW(max_step_width, "w_max [m]");
  POISE_RW(velocity_cost, "VelocityCost");
  POISE_RW(command_saturation, "σ: the references use at most σ × the fastest speed the step bounds allow");
  POISE_RW(warm_start, "start ProxQP from the previous solution");
  POISE_RW(qp_eps_abs, "ProxQP absolute tolerance");
  POISE_RW(qp_max_iter, "ProxQP iteration limit");
#undef POISE_RW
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
}

}  // namespace poise::bindings
