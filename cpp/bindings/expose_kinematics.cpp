#include <pybind11/pybind11.h>
namespace py = pybind11;
namespace poise::bindings {
void expose_kinematics(py::module_& m) { (void)m; }
}  // namespace poise::bindings
