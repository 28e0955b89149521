// poise._bench — the C++ timing loops behind bench/run.py (a per-call cost of
// ~1 µs cannot be measured through Python calls). Not RT code; its arguments
// are poise._core's types, so poise._core is imported first.
#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace poise::bindings {
void expose_bench_kinematics(py::module_& bench);
void expose_bench_dynamics(py::module_& bench);
void expose_bench_control(py::module_& bench);
void expose_bench_drivers(py::module_& bench);
void expose_bench_planning(py::module_& bench);
}  // namespace poise::bindings

PYBIND11_MODULE(_bench, m) {
  m.doc() = "C++ timing loops for bench/run.py (not RT code)";
  py::module_::import("poise._core");
  poise::bindings::expose_bench_kinematics(m);
  poise::bindings::expose_bench_dynamics(m);
  poise::bindings::expose_bench_control(m);
  poise::bindings::expose_bench_drivers(m);
  poise::bindings::expose_bench_planning(m);
}
