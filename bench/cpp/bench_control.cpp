// C++ timing loop for bench/run.py: one WBC tick (assembly + ProxQP solve).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <random>

#include "poise/control/wbc/whole_body_qp.hpp"

namespace py = pybind11;

namespace poise::bindings {

void expose_bench_control(py::module_& bench) {
  bench.def(
      "time_wbc_tick",
      [](const RobotModel& model, const WbcConfig& config, const VecX& q, const std::array<Mat2, 2>& ankle_jacobian,
         int samples, unsigned seed, bool phases, bool with_dynamics) -> py::object {
        if (q.size() != model.nq()) throw py::value_error("time_wbc_tick: q must have nq entries");
        if (samples < 1) throw py::value_error("time_wbc_tick: samples must be >= 1");
        FloatingBaseDynamics dyn(model);
        WholeBodyQp wbc(model, config);
        const VecX v = VecX::Zero(model.nv());
        dyn.update(q, v);
        WbcReferences ref;
        ref.q_posture = VecX::Zero(model.numJoints());
        ref.p_com = dyn.comPosition();
        for (int k = 0; k < 2; ++k) {
          ref.p_foot[k] = dyn.contactPosition(k);
          ref.R_foot[k] = dyn.contactRotation(k);
        }
        WbcOutput out;
        wbc.solve(dyn, q, v, ref, ankle_jacobian, out);  // init (allocates) outside the timed region
        std::mt19937 rng(seed);
        std::normal_distribution<double> noise(0.0, 0.3);  // CoM acceleration demand [m/s²]: a standing robot being pushed
        py::array_t<double> times(samples), dynamics(samples), assemble(samples), qp_update(samples), qp_solve(samples);
        auto t = times.mutable_unchecked<1>();
        auto td = dynamics.mutable_unchecked<1>();
        auto ta = assemble.mutable_unchecked<1>();
        auto tu = qp_update.mutable_unchecked<1>();
        auto ts = qp_solve.mutable_unchecked<1>();
        {
          py::gil_scoped_release release;
          const Vec3 a0 = ref.a_com;
          for (int i = 0; i < samples; ++i) {
            ref.a_com = a0 + Vec3(noise(rng), noise(rng), 0.0);
            const auto t0 = std::chrono::steady_clock::now();
            if (with_dynamics) dyn.update(q, v);  // as BalanceController's tick (and TSID's computeProblemData) do
            const auto t_dyn = std::chrono::steady_clock::now();
            wbc.solve(dyn, q, v, ref, ankle_jacobian, out);
            const auto t1 = std::chrono::steady_clock::now();
            t(i) = std::chrono::duration<double, std::micro>(t1 - t0).count();
            td(i) = std::chrono::duration<double, std::micro>(t_dyn - t0).count();
            ta(i) = out.assemble_us;
            tu(i) = out.qp_update_us;
            ts(i) = out.qp_solve_us;
          }
        }
        if (!phases) return std::move(times);
        py::dict d;
        d["total"] = times;
        d["dynamics"] = dynamics;
        d["assemble"] = assemble;
        d["qp_update"] = qp_update;
        d["qp_solve"] = qp_solve;
        d["qp_variables"] = wbc.numReducedVariables();
        return std::move(d);
      },
      py::arg("model"), py::arg("config"), py::arg("q"), py::arg("ankle_jacobians"), py::arg("samples") = 2000,
      py::arg("seed") = 1, py::arg("phases") = false, py::arg("with_dynamics") = false,
      "Per-tick time [µs] of WholeBodyQp.solve in double support on a standing robot with a randomly varying "
      "CoM acceleration demand (warm-started, as in the 1 kHz loop); with_dynamics=True times "
      "FloatingBaseDynamics.update (mass matrix, bias, Jacobians, drifts, centroidal map) before it in the same "
      "loop. phases=True returns a dict of arrays: total, dynamics, assemble (cost, constraints, elimination), "
      "qp_update, qp_solve.");
}

}  // namespace poise::bindings
