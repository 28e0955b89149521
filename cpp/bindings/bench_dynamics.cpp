#include <pybind11/pybind11.h>
namespace py = pybind11;
namespace poise::bindings {
void expose_bench_dynamics(py::module_& bench) { (void)bench; }
}  // namespace poise::bindings
