// poise._core: the parallel ankle (poise/kinematics/parallel_ankle.hpp).
// Thin: numpy ⇄ Eigen conversion, None → warm start, status → ValueError.
// Conventions: q = [roll, pitch] [rad], θ = [crank_a, crank_b] [rad],
// torques [N·m], lengths [m], vectors in the shank frame unless named _foot.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <charconv>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "fields_binding.hpp"
#include "poise/kinematics/parallel_ankle.hpp"

namespace py = pybind11;

namespace poise::bindings {
namespace {

// Shortest round-trip decimal, like Python's float repr.
std::string num(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, r.ptr);
}

template <class V>
std::string list(const V& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

std::string reprChain(const AnkleChain& c) {
  return "AnkleChain(axis_point_shank=" + list(c.axis_point_shank) + ", axis_dir_shank=" + list(c.axis_dir_shank) +
         ", crank_zero_dir_shank=" + list(c.crank_zero_dir_shank) + ", crank_radius=" + num(c.crank_radius) +
         ", rod_length=" + num(c.rod_length) + ", ball_point_foot=" + list(c.ball_point_foot) + ")";
}

std::string reprGeometry(const AnkleGeometry& g) {
  return "AnkleGeometry(chain_a=" + reprChain(g.chain_a) + ", chain_b=" + reprChain(g.chain_b) +
         ", roll_min=" + num(g.roll_min) + ", roll_max=" + num(g.roll_max) + ", pitch_min=" + num(g.pitch_min) +
         ", pitch_max=" + num(g.pitch_max) + ", crank_min=" + num(g.crank_min) + ", crank_max=" + num(g.crank_max) +
         ")";
}

// ok and out_of_range return normally; the others have no usable result.
void raiseIfFailed(AnkleStatus s, const char* method, const char* input_name, const Vec2& input) {
  if (s == AnkleStatus::kOk || s == AnkleStatus::kOutOfRange) return;
  throw py::value_error(std::string("ParallelAnkle.") + method + ": " + to_string(s) + " for " + input_name +
                        " = " + list(input) + " rad");
}

int checkChain(int chain) {
  if (chain != 0 && chain != 1) throw py::index_error("chain must be 0 (a) or 1 (b), got " + std::to_string(chain));
  return chain;
}

// q from forward when not given (warm-started, like the control loop).
Vec2 qFor(ParallelAnkle& a, const Vec2& theta, const std::optional<Vec2>& q, const char* method) {
  if (q) return *q;
  Vec2 out;
  raiseIfFailed(a.forward(theta, out), method, "theta", theta);
  return out;
}

Mat2 jacobianFor(ParallelAnkle& a, const Vec2& theta, const std::optional<Vec2>& q, const char* method) {
  const Vec2 qq = qFor(a, theta, q, method);
  Mat2 J;
  const AnkleStatus s = a.jacobian(theta, qq, J);
  if (s != AnkleStatus::kOk)
    throw py::value_error(std::string("ParallelAnkle.") + method + ": " + to_string(s) + " at theta = " +
                          list(theta) + " rad, q = " + list(qq) + " rad");
  return J;
}

}  // namespace

void expose_kinematics(py::module_& m) {
  py::enum_<AnkleStatus>(m, "AnkleStatus", "Outcome of a parallel-ankle computation")
      .value("ok", AnkleStatus::kOk)
      .value("outside_workspace", AnkleStatus::kOutsideWorkspace,
             "no real solution (IK), loop does not close (FK), or non-finite input")
      .value("near_singular", AnkleStatus::kNearSingular, "a singularity measure is below singular_threshold")
      .value("out_of_range", AnkleStatus::kOutOfRange, "solved, but q or theta is beyond its limit")
      .value("not_converged", AnkleStatus::kNotConverged, "FK Newton hit the iteration cap");

  py::class_<AnkleChain> chain(m, "AnkleChain", "One actuated chain: crank -> rod -> ball joint on the foot (SI units)");
  chain.def(py::init([](const Vec3& axis_point_shank, const Vec3& axis_dir_shank, const Vec3& crank_zero_dir_shank,
                       double crank_radius, double rod_length, const Vec3& ball_point_foot) {
             return AnkleChain{axis_point_shank, axis_dir_shank, crank_zero_dir_shank, crank_radius, rod_length,
                               ball_point_foot};
           }),
           py::kw_only(), py::arg("axis_point_shank") = Vec3(Vec3::Zero()),
           py::arg("axis_dir_shank") = Vec3(Vec3::UnitY()), py::arg("crank_zero_dir_shank") = Vec3(-Vec3::UnitX()),
           py::arg("crank_radius") = 0.05, py::arg("rod_length") = 0.30,
           py::arg("ball_point_foot") = Vec3(Vec3::Zero()))
      .def("__repr__", &reprChain);
  defFields(chain);

  py::class_<AnkleGeometry> geometry(m, "AnkleGeometry", "Geometry and limits of one ankle (SI units, angles in rad)");
  geometry.def(py::init([](const AnkleChain& chain_a, const AnkleChain& chain_b, std::optional<double> roll_min,
                       std::optional<double> roll_max, std::optional<double> pitch_min,
                       std::optional<double> pitch_max, std::optional<double> crank_min,
                       std::optional<double> crank_max) {
             AnkleGeometry g;  // unspecified limits keep the C++ defaults
             g.chain_a = chain_a;
             g.chain_b = chain_b;
             g.roll_min = roll_min.value_or(g.roll_min);
             g.roll_max = roll_max.value_or(g.roll_max);
             g.pitch_min = pitch_min.value_or(g.pitch_min);
             g.pitch_max = pitch_max.value_or(g.pitch_max);
             g.crank_min = crank_min.value_or(g.crank_min);
             g.crank_max = crank_max.value_or(g.crank_max);
             return g;
           }),
           py::kw_only(), py::arg("chain_a") = AnkleChain{}, py::arg("chain_b") = AnkleChain{},
           py::arg("roll_min") = py::none(), py::arg("roll_max") = py::none(), py::arg("pitch_min") = py::none(),
           py::arg("pitch_max") = py::none(), py::arg("crank_min") = py::none(), py::arg("crank_max") = py::none(),
           "Limits default to roll ±40°, pitch −40°…+20°, crank −70°…+50° (in rad)")
      .def("__repr__", &reprGeometry);
  defFields(geometry);

  py::class_<ParallelAnkle>(m, "ParallelAnkle",
                            "Kinematics of the 2-DOF parallel ankle. q = [roll, pitch] rad, theta = [crank_a, "
                            "crank_b] rad. forward() without q0 warm-starts from its last converged solution.")
      .def(py::init<const AnkleGeometry&>(), py::arg("geometry"),
           "Validates the geometry; raises ValueError naming the offending field")
      .def_property_readonly("geometry", [](const ParallelAnkle& a) { return a.geometry(); },
                             "A copy of the (normalized) geometry")
      .def_property("warm_start", &ParallelAnkle::warmStart, &ParallelAnkle::setWarmStart,
                    "q used as the initial guess by forward(theta) without q0 [rad]")
      .def_readonly_static("max_newton_iterations", &ParallelAnkle::kMaxNewtonIterations)
      .def_readonly_static("tolerance", &ParallelAnkle::kTolerance, "FK step tolerance [rad]")
      .def_readonly_static("singular_threshold", &ParallelAnkle::kSingularThreshold,
                           "on |det J_x|/(|c_a||c_b|) and |J_theta,ii|/r_i (dimensionless)")
      .def_static("foot_rotation", &ParallelAnkle::footRotation, py::arg("q"),
                  "R_shank_foot = Ry(pitch) Rx(roll), 3x3")
      .def(
          "inverse",
          [](const ParallelAnkle& a, const Vec2& q) {
            Vec2 theta = Vec2::Zero();
            raiseIfFailed(a.inverse(q, theta), "inverse", "q", q);
            return theta;
          },
          py::arg("q"),
          "Closed-form IK q [rad] -> theta [rad]. Raises ValueError unless the status is ok or out_of_range "
          "(use try_inverse for the status).")
      .def(
          "try_inverse",
          [](const ParallelAnkle& a, const Vec2& q) {
            Vec2 theta = Vec2::Zero();
            const AnkleStatus s = a.inverse(q, theta);
            return std::make_pair(theta, s);
          },
          py::arg("q"), "(theta [rad], AnkleStatus); never raises; theta = 0 when no solution")
      .def(
          "forward",
          [](ParallelAnkle& a, const Vec2& theta, const std::optional<Vec2>& q0) {
            Vec2 q;
            raiseIfFailed(q0 ? a.forward(theta, *q0, q) : a.forward(theta, q), "forward", "theta", theta);
            return q;
          },
          py::arg("theta"), py::arg("q0") = py::none(),
          "Newton FK theta [rad] -> q [rad] from q0 (None: warm start from the last converged solution). Raises "
          "ValueError unless the status is ok or out_of_range.")
      .def(
          "try_forward",
          [](ParallelAnkle& a, const Vec2& theta, const std::optional<Vec2>& q0) {
            Vec2 q;
            const AnkleStatus s = q0 ? a.forward(theta, *q0, q) : a.forward(theta, q);
            return std::make_pair(q, s);
          },
          py::arg("theta"), py::arg("q0") = py::none(),
          "(q [rad], AnkleStatus); never raises; on failure q is the initial guess")
      .def(
          "jacobian",
          [](ParallelAnkle& a, const Vec2& theta, const std::optional<Vec2>& q) {
            return jacobianFor(a, theta, q, "jacobian");
          },
          py::arg("theta"), py::arg("q") = py::none(),
          "J_a = dq/dtheta (2x2) at (theta, q); q None: from forward(theta). Raises ValueError near a singularity.")
      .def(
          "actuator_torque",
          [](ParallelAnkle& a, const Vec2& theta, const Vec2& tau_q, const std::optional<Vec2>& q) {
            return ParallelAnkle::actuatorTorque(jacobianFor(a, theta, q, "actuator_torque"), tau_q);
          },
          py::arg("theta"), py::arg("tau_q"), py::arg("q") = py::none(),
          "Crank torques [N m] for ankle torques tau_q = [roll, pitch] [N m]: J_a^T tau_q")
      .def(
          "ankle_torque",
          [](ParallelAnkle& a, const Vec2& theta, const Vec2& tau_theta, const std::optional<Vec2>& q) {
            return ParallelAnkle::ankleTorque(jacobianFor(a, theta, q, "ankle_torque"), tau_theta);
          },
          py::arg("theta"), py::arg("tau_theta"), py::arg("q") = py::none(),
          "Ankle torques [N m] for crank torques tau_theta [N m]: J_a^-T tau_theta")
      .def("closure_residual", &ParallelAnkle::closureResidual, py::arg("theta"), py::arg("q"),
           "|B_i - C_i| - l_i [m] for both chains (zero when the loop closes)")
      .def(
          "crank_tip",
          [](const ParallelAnkle& a, int chain, double theta) { return a.crankTip(checkChain(chain), theta); },
          py::arg("chain"), py::arg("theta"), "B_i in the shank frame [m]; chain 0 = a, 1 = b; theta [rad]")
      .def(
          "ball_point",
          [](const ParallelAnkle& a, int chain, const Vec2& q) { return a.ballPoint(checkChain(chain), q); },
          py::arg("chain"), py::arg("q"), "C_i in the shank frame [m]; chain 0 = a, 1 = b; q [rad]")
      .def("in_ankle_range", &ParallelAnkle::inAnkleRange, py::arg("q"))
      .def("in_actuator_range", &ParallelAnkle::inActuatorRange, py::arg("theta"))
      .def("__repr__", [](const ParallelAnkle& a) { return "ParallelAnkle(" + reprGeometry(a.geometry()) + ")"; });
}

}  // namespace poise::bindings
