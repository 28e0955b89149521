// Filled in by the MuJoCo robot adapter (poise_sim); until then nothing is exposed.
#include <pybind11/pybind11.h>
namespace py = pybind11;
namespace poise::bindings {
void expose_sim(py::module_& m) { (void)m; }
}  // namespace poise::bindings
