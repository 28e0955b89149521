// poise._core.bench: C++ timing loop for the ankle figure of bench/run.py.
// Not RT code (it allocates the trajectory and the result up front).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "poise/kinematics/parallel_ankle.hpp"

namespace py = pybind11;

namespace poise::bindings {
namespace {

// A smooth random walk of ankle angles at 1 kHz: the angular velocity is an
// Ornstein–Uhlenbeck process (σ ≈ 2 rad/s, correlation time 0.1 s), and the
// walk bounces off the ankle limits shrunk by 5 % and off any pose the ankle
// cannot solve in range, so every tick is a valid, slowly varying target.
std::vector<Vec2> randomWalk(const ParallelAnkle& ankle, std::size_t n, std::mt19937_64& rng) {
  const AnkleGeometry& g = ankle.geometry();
  const double dt = 1e-3, tau = 0.1, sigma = 2.0;
  const Vec2 lo(g.roll_min, g.pitch_min), hi(g.roll_max, g.pitch_max);
  const Vec2 mid = 0.5 * (lo + hi), half = 0.5 * 0.95 * (hi - lo);
  std::normal_distribution<double> noise(0.0, sigma * std::sqrt(2.0 * dt / tau));
  std::vector<Vec2> out(n);
  Vec2 q = Vec2::Zero(), v = Vec2::Zero(), theta;
  for (std::size_t k = 0; k < n; ++k) {
    v += -v * (dt / tau) + Vec2(noise(rng), noise(rng));
    const Vec2 next = q + v * dt;
    if (((next - mid).cwiseAbs() - half).maxCoeff() > 0.0 || ankle.inverse(next, theta) != AnkleStatus::kOk)
      v = -v;  // bounce: stay at q this tick
    else
      q = next;
    out[k] = q;
  }
  return out;
}

bool solved(AnkleStatus s) { return s == AnkleStatus::kOk || s == AnkleStatus::kOutOfRange; }

}  // namespace

void expose_bench_kinematics(py::module_& bench) {
  bench.def(
      "time_ankle_both",
      [](const ParallelAnkle& left_in, const ParallelAnkle& right_in, int samples, int batch, std::uint64_t seed) {
        if (samples <= 0 || batch <= 0) throw py::value_error("samples and batch must be positive");
        // Private copies: the warm starts evolve here, not in the caller's objects.
        ParallelAnkle ankles[2] = {left_in, right_in};
        const std::size_t n = static_cast<std::size_t>(samples) * static_cast<std::size_t>(batch);
        std::mt19937_64 rng(seed);
        const std::vector<Vec2> traj[2] = {randomWalk(ankles[0], n, rng), randomWalk(ankles[1], n, rng)};
        std::vector<double> times(static_cast<std::size_t>(samples));
        long failures = 0;
        double sink = 0.0;
        {
          py::gil_scoped_release nogil;
          for (int a = 0; a < 2; ++a) ankles[a].setWarmStart(traj[a][0]);
          std::size_t k = 0;
          for (int s = 0; s < samples; ++s) {
            const auto t0 = std::chrono::steady_clock::now();
            for (int b = 0; b < batch; ++b, ++k) {
              for (int a = 0; a < 2; ++a) {  // one 1 kHz tick, both ankles
                Vec2 theta, q;
                Mat2 J;
                const bool ok = solved(ankles[a].inverse(traj[a][k], theta)) &&
                                solved(ankles[a].forward(theta, q)) &&  // warm: previous tick's q
                                ankles[a].jacobian(theta, q, J) == AnkleStatus::kOk;
                failures += ok ? 0 : 1;
                sink += J(0, 0) + q[1];
              }
            }
            const auto t1 = std::chrono::steady_clock::now();
            times[static_cast<std::size_t>(s)] = std::chrono::duration<double, std::micro>(t1 - t0).count() / batch;
          }
        }
        if (failures > 0 || !std::isfinite(sink))
          throw std::runtime_error("time_ankle_both: " + std::to_string(failures) +
                                   " iterations failed; the timing would not be representative");
        return py::array_t<double>(static_cast<py::ssize_t>(times.size()), times.data());
      },
      py::arg("left"), py::arg("right"), py::arg("samples"), py::arg("batch"), py::arg("seed") = 0,
      "Per-iteration time [µs] of one 1 kHz tick for both ankles: inverse(q) + forward(theta) warm-started from "
      "the previous tick + jacobian, over a smooth random walk of in-range q. Returns `samples` values, each the "
      "mean over `batch` consecutive ticks (steady_clock, GIL released).");
}

}  // namespace poise::bindings
