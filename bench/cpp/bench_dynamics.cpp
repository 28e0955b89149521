// poise._core.bench.time_dynamics — C++ timing loops for bench/figures_dynamics.py.
// Random states are drawn before the timed region; the GIL is released while
// timing. Not RT code.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include "poise/dynamics/floating_base_dynamics.hpp"
#include "poise/model/robot_model.hpp"

namespace py = pybind11;

namespace poise::bindings {

namespace {

using CRef = Eigen::Ref<const Eigen::VectorXd>;
constexpr double kPi = 3.14159265358979323846;

struct RandomState {
  VecX q, v, a;
};

/// Base within ±1 m, uniform random orientation, joints uniform within the URDF
/// limits (clipped to ±π), v and a uniform in ±2 (rad/s, rad/s²).
std::vector<RandomState> randomStates(const RobotModel& model, int count, unsigned long long seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n01;
  std::vector<RandomState> states(static_cast<std::size_t>(count));
  const VecX& lo = model.jointLowerLimits();
  const VecX& hi = model.jointUpperLimits();
  for (auto& s : states) {
    s.q.resize(model.nq());
    s.v.resize(model.nv());
    s.a.resize(model.nv());
    for (int i = 0; i < 3; ++i) s.q[i] = u(rng);
    Eigen::Vector4d quat(n01(rng), n01(rng), n01(rng), n01(rng));
    s.q.segment<4>(3) = quat.normalized();
    for (int j = 0; j < model.numJoints(); ++j) {
      const double l = std::max(lo[j], -kPi), h = std::min(hi[j], kPi);
      s.q[7 + j] = l < h ? l + 0.5 * (u(rng) + 1.0) * (h - l) : 0.0;
    }
    for (int i = 0; i < model.nv(); ++i) {
      s.v[i] = 2.0 * u(rng);
      s.a[i] = 2.0 * u(rng);
    }
  }
  return states;
}

/// Per-call time [µs] of `fn(state)`, `samples` batches of `batch` calls.
py::array_t<double> timeLoop(const std::function<void(const RandomState&)>& fn,
                             const std::vector<RandomState>& states, int samples, int batch) {
  std::vector<double> out(static_cast<std::size_t>(samples));
  {
    py::gil_scoped_release release;
    const std::size_t ns = states.size();
    for (std::size_t i = 0; i < std::min<std::size_t>(ns, 64); ++i) fn(states[i]);  // warm-up
    std::size_t next = 0;
    for (int s = 0; s < samples; ++s) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int b = 0; b < batch; ++b) {
        fn(states[next]);
        next = next + 1 == ns ? 0 : next + 1;
      }
      const auto t1 = std::chrono::steady_clock::now();
      out[static_cast<std::size_t>(s)] = std::chrono::duration<double, std::micro>(t1 - t0).count() / batch;
    }
  }
  py::array_t<double> result(static_cast<py::ssize_t>(out.size()));
  std::copy(out.begin(), out.end(), result.mutable_data());
  return result;
}

}  // namespace

void expose_bench_dynamics(py::module_& bench) {
  bench.def(
      "time_dynamics",
      [](const RobotModel& model, const std::string& which, int samples, int batch, unsigned long long seed) {
        static const char* kValid = "'rnea', 'crba', 'centroidal', 'update'";
        if (which != "rnea" && which != "crba" && which != "centroidal" && which != "update")
          throw py::value_error("time_dynamics(which='" + which + "'): unknown; valid names are " + kValid);
        if (samples < 1 || batch < 1)
          throw py::value_error("time_dynamics: samples and batch must be >= 1 (got samples=" +
                                std::to_string(samples) + ", batch=" + std::to_string(batch) + ")");
        const std::vector<RandomState> states = randomStates(model, 256, seed);
        const pinocchio::Model& pm = model.pin();
        if (which == "rnea") {
          pinocchio::Data data(pm);
          return timeLoop([&](const RandomState& s) { pinocchio::rnea(pm, data, CRef(s.q), CRef(s.v), CRef(s.a)); },
                          states, samples, batch);
        }
        if (which == "crba") {
          pinocchio::Data data(pm);
          return timeLoop([&](const RandomState& s) { pinocchio::crba(pm, data, CRef(s.q)); }, states, samples,
                          batch);
        }
        FloatingBaseDynamics dyn(model);
        if (which == "centroidal")
          return timeLoop([&](const RandomState& s) { dyn.updateCentroidal(s.q, s.v); }, states, samples, batch);
        return timeLoop([&](const RandomState& s) { dyn.update(s.q, s.v); }, states, samples, batch);
      },
      py::arg("model"), py::arg("which"), py::arg("samples") = 2000, py::arg("batch") = 20, py::arg("seed") = 0,
      "Per-call time [us] of a dynamics kernel on `model` at random states (drawn before timing, 256 of them\n"
      "cycled), as an array of `samples` batch means of `batch` calls each. which:\n"
      "  'rnea'       pinocchio::rnea(q, v, a)  (own Data)\n"
      "  'crba'       pinocchio::crba(q)        (upper triangle, own Data)\n"
      "  'centroidal' FloatingBaseDynamics.update_centroidal(q, v): dccrba -> A_G, h_G, Adot_G v, CoM, J_com\n"
      "  'update'     FloatingBaseDynamics.update(q, v): everything.\n"
      "The GIL is released while timing.");
}

}  // namespace poise::bindings
