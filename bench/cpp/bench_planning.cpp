// C++ timing loop for bench/run.py: one LipmMpc.solve (N = 10 by default),
// warm-started as in the closed loop — a simulated LIPM walker re-planned at
// a fixed rate, so the state changes slowly between solves and the stance
// foot switches every T_s. A random CoM velocity disturbance each period (the
// plant is never exactly the model) keeps the warm start from being exact.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "poise/planning/lipm_mpc.hpp"

namespace py = pybind11;

namespace poise::bindings {

void expose_bench_planning(py::module_& bench) {
  bench.def(
      "time_mpc_solve",
      [](const LipmMpcConfig& config, double speed, double rate_hz, int samples, double noise_mps,
         unsigned seed) -> py::dict {
        if (samples < 1) throw py::value_error("time_mpc_solve: samples must be >= 1");
        if (!(rate_hz > 0.0)) throw py::value_error("time_mpc_solve: rate_hz must be > 0");
        LipmMpc mpc(config);
        const double T = config.step_duration, dt = 1.0 / rate_hz, w = mpc.omega();
        LipmMpcInput in;
        in.p_stance_world = Vec2(0.0, -0.5 * config.step_width);
        in.stance_side = FootSide::kRight;
        in.v_cmd_heading = Vec2(speed, 0.0);
        double t_in_step = 0.0;
        in.v_com_world.y() = -w * 0.5 * config.step_width * std::tanh(0.5 * w * T);  // on the lateral sway orbit
        std::mt19937 rng(seed);
        std::normal_distribution<double> noise(0.0, noise_mps);
        py::array_t<double> times(samples);
        py::array_t<int> iterations(samples), status(samples);
        auto t = times.mutable_unchecked<1>();
        auto it = iterations.mutable_unchecked<1>();
        auto st = status.mutable_unchecked<1>();
        {
          py::gil_scoped_release release;
          for (int i = -50; i < samples; ++i) {  // 50 untimed solves: start-up and caches
            in.time_remaining = T - t_in_step;
            const auto t0 = std::chrono::steady_clock::now();
            const LipmMpcStatus s = mpc.solve(in);
            const auto t1 = std::chrono::steady_clock::now();
            if (i >= 0) {
              t(i) = std::chrono::duration<double, std::micro>(t1 - t0).count();
              it(i) = mpc.plan().qp_iterations;
              st(i) = s == LipmMpcStatus::kSolved ? 0 : 100 + mpc.plan().qp_status;
            }
            const double h = std::min(dt, T - t_in_step);  // the walker: exact LIPM in the step
            for (int a = 0; a < 2; ++a) {
              const Vec2 x = lipmInStep(w, Vec2(in.c_com_world[a], in.v_com_world[a]), in.p_stance_world[a], h);
              in.c_com_world[a] = x[0];
              in.v_com_world[a] = x[1];
            }
            t_in_step += h;
            in.v_com_world += Vec2(noise(rng), noise(rng));
            if (t_in_step >= T - 1e-12) {
              in.p_stance_world = mpc.plan().footsteps_world.row(0).transpose();
              in.stance_side = in.stance_side == FootSide::kLeft ? FootSide::kRight : FootSide::kLeft;
              t_in_step = 0.0;
            }
          }
        }
        py::dict d;
        d["total"] = times;
        d["iterations"] = iterations;
        d["status"] = status;
        d["qp_variables"] = mpc.numVariables();
        d["qp_inequalities"] = mpc.numInequalities();
        return d;
      },
      py::arg("config"), py::arg("speed") = 0.48, py::arg("rate_hz") = 100.0, py::arg("samples") = 3000,
      py::arg("noise_mps") = 0.002, py::arg("seed") = 1,
      "Per-solve time [µs] of LipmMpc.solve, warm-started, on a LIPM walker at `speed` [m/s] re-planned at "
      "`rate_hz`, its CoM velocity disturbed by N(0, noise_mps²) per axis each period: a dict of arrays total, "
      "iterations, status (0 = solved, else 100 + ProxQP's QPSolverOutput).");
}

}  // namespace poise::bindings
