// poise._core — the pybind11 module. Each capability exposes itself from its
// own expose_<module>.cpp; this file only wires them together. (The C++
// timing loops of bench/run.py are a module of their own: bench/cpp.)
#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace poise::bindings {
void expose_kinematics(py::module_& m);
void expose_dynamics(py::module_& m);
void expose_control(py::module_& m);
void expose_estimation(py::module_& m);
void expose_sim(py::module_& m);
void expose_balance(py::module_& m);
void expose_planning(py::module_& m);
void expose_rt(py::module_& m);
void expose_virtual_robot(py::module_& m);
void expose_walking(py::module_& m);
}  // namespace poise::bindings

PYBIND11_MODULE(_core, m) {
  m.doc() = "poise C++ core: parallel-ankle kinematics, floating-base and centroidal dynamics";
  poise::bindings::expose_kinematics(m);
  poise::bindings::expose_dynamics(m);
  poise::bindings::expose_control(m);
  poise::bindings::expose_estimation(m);
  poise::bindings::expose_sim(m);
  poise::bindings::expose_balance(m);
  poise::bindings::expose_planning(m);
  poise::bindings::expose_rt(m);
  poise::bindings::expose_virtual_robot(m);
  poise::bindings::expose_walking(m);
}
