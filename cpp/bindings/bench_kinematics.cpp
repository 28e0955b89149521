#include <pybind11/pybind11.h>
namespace py = pybind11;
namespace poise::bindings {
void expose_bench_kinematics(py::module_& bench) { (void)bench; }
}  // namespace poise::bindings
