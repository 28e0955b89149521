// C++ timing loops for bench/run.py: one WBC tick (assembly + ProxQP solve); one GMC solve (the support
// base, the PD law and the potentials' minimum on the forcing space);
// the closed loop paced at the real-time rate (the controller's tick as
// poise_rt runs it: one per period, the thread away from it in between).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>

#include "poise/control/balance/balance_indicators.hpp"
#include "poise/control/gmc/gmc_pd_law.hpp"
#include "poise/control/gmc/gmc_potential.hpp"
#include "poise/control/gmc/support_base.hpp"
#include "poise/control/wbc/whole_body_qp.hpp"
#include "poise/sim/closed_loop.hpp"

namespace py = pybind11;

namespace poise::bindings {

namespace {
std::int64_t monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

void expose_bench_control(py::module_& bench) {
  bench.def(
      "run_closed_loop_paced",
      [](ClosedLoopSimulation& sim, double seconds, double period, double spin) {
        if (!(period > 0.0) || !(spin >= 0.0) || spin >= period)
          throw py::value_error("run_closed_loop_paced: expected period > 0 and 0 <= spin < period");
        const std::int64_t period_ns = std::llround(period * 1e9), spin_ns = std::llround(spin * 1e9);
        py::gil_scoped_release release;
        std::int64_t deadline = monotonicNs() + period_ns;
        const double end = sim.time() + seconds;
        while (!sim.finished() && sim.time() < end - 0.5 * period) {
          // absolute deadlines as PeriodicClock: sleep to (deadline − spin), busy-wait to the deadline
          const std::int64_t wake = deadline - spin_ns;
          if (monotonicNs() < wake) {
            const timespec ts{static_cast<time_t>(wake / 1'000'000'000), static_cast<long>(wake % 1'000'000'000)};
            while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
            }
          }
          while (monotonicNs() < deadline) {
          }
          sim.advance(period);
          deadline += period_ns;
          const std::int64_t now = monotonicNs();
          if (now > deadline) deadline += ((now - deadline) / period_ns + 1) * period_ns;  // overran: skip
        }
        return sim.time();
      },
      py::arg("sim"), py::arg("seconds"), py::arg("period") = 0.001, py::arg("spin") = 0.0,
      "Advances a begun ClosedLoopSimulation by `seconds`, `period` of simulated time (one controller tick when "
      "it is the controller's dt) per `period` of the wall clock "
      "(absolute deadlines on CLOCK_MONOTONIC: sleep to the deadline − spin, busy-wait the rest), as poise_rt "
      "paces its tick; the tick times land in the simulation's log (tick_us). Returns the simulated time.");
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
        py::array_t<double> times(samples), dynamics(samples), assemble(samples), qp_update(samples), qp_solve(samples),
            iterations(samples), violation(samples);
        auto ti = iterations.mutable_unchecked<1>();
        auto tv = violation.mutable_unchecked<1>();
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
            ti(i) = out.iterations;
            tv(i) = out.limit_violation_max;
          }
        }
        if (!phases) return std::move(times);
        py::dict d;
        d["total"] = times;
        d["dynamics"] = dynamics;
        d["assemble"] = assemble;
        d["qp_update"] = qp_update;
        d["qp_solve"] = qp_solve;
        d["iterations"] = iterations;
        d["limit_violation"] = violation;
        d["qp_variables"] = wbc.numReducedVariables();
        return std::move(d);
      },
      py::arg("model"), py::arg("config"), py::arg("q"), py::arg("ankle_jacobians"), py::arg("samples") = 2000,
      py::arg("seed") = 1, py::arg("phases") = false, py::arg("with_dynamics") = false,
      "Per-tick time [µs] of WholeBodyQp.solve in double support on a standing robot with a randomly varying "
      "CoM acceleration demand (warm-started, as in the 1 kHz loop); with_dynamics=True times "
      "FloatingBaseDynamics.update (mass matrix, bias, Jacobians, drifts, centroidal map) before it in the same "
      "loop. phases=True returns a dict of arrays: total, dynamics, assemble (cost, constraints, elimination), "
      "qp_update, qp_solve, iterations (ProxQP's, or the jerk-level solve's passes) and limit_violation (solver jerk: "
      "the largest excess of a limit row over its bound).");
  bench.def(
      "time_gmc_solve",
      [](const RobotModel& model, const WbcConfig& config, const VecX& q, const Mat3& inertia, int samples,
         unsigned seed) -> py::dict {
        if (q.size() != model.nq()) throw py::value_error("time_gmc_solve: q must have nq entries");
        if (samples < 1) throw py::value_error("time_gmc_solve: samples must be >= 1");
        FloatingBaseDynamics dyn(model);
        dyn.update(q, VecX::Zero(model.nv()));
        const gmc::GlobalBody body{model.mass(), model.gravity()};
        const Vec3 cm = dyn.comPosition();
        const double ground = 0.5 * (dyn.contactPosition(0).z() + dyn.contactPosition(1).z());
        const gmc::GmcPdLaw law(gmc::GmcPdConfig{}, body, cm.z() - ground);
        gmc::GmcPotential potential(gmc::GmcPotentialConfig{}, body, cm.z() - ground);
        std::array<Vec2, 8> corners;  // both soles' corners, world x-y [m]
        const WbcSole& sole = config.sole;
        for (int k = 0; k < 2; ++k) {
          const auto c = soleCorners(dyn.contactPosition(k), dyn.contactRotation(k), sole.toe, sole.heel, sole.half_width);
          std::copy(c.begin(), c.end(), corners.begin() + 4 * k);
        }
        gmc::GlobalState state;
        state.cm = cm;
        state.inertia = inertia;
        gmc::GlobalTargets target;
        target.cm = cm;
        std::mt19937 rng(seed);
        std::normal_distribution<double> noise(0.0, 0.3);  // as time_wbc_tick: a CoM acceleration demand [m/s²]
        py::array_t<double> times(samples), iterations(samples);
        auto t = times.mutable_unchecked<1>();
        auto it = iterations.mutable_unchecked<1>();
        int converged = 0;
        {
          py::gil_scoped_release release;
          gmc::SupportBase base;
          for (int i = 0; i < samples; ++i) {
            target.momentum_rate = body.mass * Vec3(noise(rng), noise(rng), 0.0);
            const auto t0 = std::chrono::steady_clock::now();
            base.build(corners);
            const gmc::GmcPdOutput f_des = law.compute(state, target);
            potential.setState(state.cm, ground);
            potential.setDesired(f_des.forcing);
            potential.setSupportBase(base);
            const gmc::GmcSolution sol = potential.minimize();
            const auto t1 = std::chrono::steady_clock::now();
            t(i) = std::chrono::duration<double, std::micro>(t1 - t0).count();
            it(i) = sol.iterations;
            converged += sol.status == gmc::GmcSolveStatus::kConverged ? 1 : 0;
          }
        }
        py::dict d;
        d["total"] = times;
        d["iterations"] = iterations;
        d["converged"] = converged;
        return d;
      },
      py::arg("model"), py::arg("config"), py::arg("q"), py::arg("inertia"), py::arg("samples") = 2000,
      py::arg("seed") = 1,
      "Per-tick time [µs] of one GMC solve on the standing robot with time_wbc_tick's randomly varying CoM "
      "acceleration demand (as ṗ_tar): the support base of both soles' corners (the hull, its area matrix), "
      "the GMC PD law and the minimum of V_GS + V_SB on the forcing space. inertia: the whole-body inertia "
      "about the CM at q [kg·m²], world. Returns a dict: total, iterations (per sample), converged (count).");
}

}  // namespace poise::bindings
