// poise._core — RobotModel, FloatingBaseDynamics and the ZMP helpers.
// Thin: sizes are checked here (the C++ update() only asserts) and every
// accessor returns a numpy copy.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <map>
#include <utility>
#include <sstream>
#include <string>
#include <vector>

#include "poise/dynamics/floating_base_dynamics.hpp"
#include "poise/dynamics/zmp.hpp"
#include "poise/model/robot_model.hpp"

namespace py = pybind11;

namespace poise::bindings {

namespace {

using CArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shapeOf(const CArray& a) {
  std::ostringstream os;
  os << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) os << (i ? ", " : "") << a.shape(i) << (a.ndim() == 1 ? "," : "");
  os << ")";
  return os.str();
}

CArray asArray(const py::handle& obj, const std::string& what) {
  CArray a = CArray::ensure(obj);
  if (!a) throw py::value_error(what + ": expected an array of floats");
  return a;
}

/// 1-D float array of length n → VecX; ValueError naming the argument otherwise.
VecX toVector(const py::handle& obj, Eigen::Index n, const std::string& what) {
  const CArray a = asArray(obj, what);
  if (a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error(what + ": expected shape (" + std::to_string(n) + ",), got " + shapeOf(a));
  return Eigen::Map<const VecX>(a.data(), n);
}

Vec3 toVec3(const py::handle& obj, const std::string& what) { return toVector(obj, 3, what); }

/// (N, 3) float array → rows; N given by `n` if ≥ 0 (else free).
std::vector<Vec3> toRows3(const py::handle& obj, py::ssize_t n, const std::string& what) {
  const CArray a = asArray(obj, what);
  if (a.ndim() != 2 || a.shape(1) != 3 || (n >= 0 && a.shape(0) != n))
    throw py::value_error(what + ": expected shape (" + (n >= 0 ? std::to_string(n) : std::string("N")) +
                          ", 3), got " + shapeOf(a));
  std::vector<Vec3> rows(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) rows[static_cast<std::size_t>(i)] = Vec3(a.at(i, 0), a.at(i, 1), a.at(i, 2));
  return rows;
}

int checkContact(const FloatingBaseDynamics& d, int k) {
  const int nc = static_cast<int>(d.model().contactFrames().size());
  if (k < 0 || k >= nc)
    throw py::index_error("contact index " + std::to_string(k) + " out of range: the model has " +
                          std::to_string(nc) + " contact frame(s)");
  return k;
}

/// q, v from Python with the sizes of the model and a unit base quaternion.
std::pair<VecX, VecX> toState(const FloatingBaseDynamics& d, const py::handle& q, const py::handle& v) {
  VecX qq = toVector(q, d.model().nq(), "q");
  VecX vv = toVector(v, d.model().nv(), "v");
  const double qn = qq.segment<4>(3).norm();
  if (!(std::abs(qn - 1.0) < 1e-6))
    throw py::value_error("q[3:7]: the base quaternion (x, y, z, w) must be normalised, got |quat| = " +
                          std::to_string(qn));
  return {std::move(qq), std::move(vv)};
}

std::size_t checkFrame(const FloatingBaseDynamics& d, std::size_t id) {
  const auto nf = static_cast<std::size_t>(d.model().numFrames());
  if (id >= nf)
    throw py::index_error("frame id " + std::to_string(id) + " out of range: the model has " + std::to_string(nf) +
                          " frames");
  return id;
}

constexpr const char* kCoordinates =
    "Coordinates (Pinocchio free flyer, SI units):\n"
    "  q = [p_base_world (3) [m], quat_world_base (x, y, z, w) (4), q_joints (n_j) [rad]]   nq = 7 + n_j\n"
    "  v = [v_base (3) [m/s] linear velocity of the base origin in BASE axes,\n"
    "       omega_base (3) [rad/s] in BASE axes, qdot_joints (n_j) [rad/s]]                 nv = 6 + n_j\n"
    "Joint i (joint_names[i]) is q[7 + i], v[6 + i]. World: z up, gravity -9.81 z.";

}  // namespace

void expose_dynamics(py::module_& m) {
  // ------------------------------------------------------------------ RobotModel
  py::class_<RobotModel>(m, "RobotModel",
                         (std::string("Immutable rigid-body model of a floating-base robot (Pinocchio model built "
                                      "from a URDF with a free-flyer root).\n\n") +
                          kCoordinates)
                             .c_str())
      .def_static(
          "from_urdf",
          [](const std::string& urdf, const std::map<std::string, double>& armature,
             const std::vector<std::string>& contact_frames) {
            RobotModelOptions o;
            o.armature.assign(armature.begin(), armature.end());
            o.contact_frames = contact_frames;
            return RobotModel::fromUrdf(urdf, o);
          },
          py::arg("urdf"), py::arg("armature") = std::map<std::string, double>{},
          py::arg("contact_frames") = std::vector<std::string>{},
          "Parse URDF text (not a path) with a free-flyer root.\n\n"
          "armature: {joint name: reflected rotor inertia [kg m^2]} added to the mass-matrix diagonal.\n"
          "contact_frames: names of the foot contact frames (e.g. ['left_sole', 'right_sole']); index k of\n"
          "FloatingBaseDynamics.contact_* follows this order.\n"
          "Raises ValueError naming the field and value (unparsable URDF, unsupported joint type, unknown or\n"
          "negative armature, missing contact frame).")
      .def_property_readonly("nq", &RobotModel::nq, "configuration size 7 + n_j")
      .def_property_readonly("nv", &RobotModel::nv, "velocity size 6 + n_j")
      .def_property_readonly("num_joints", &RobotModel::numJoints, "actuated (non-root) DoFs n_j")
      .def_property_readonly("mass", &RobotModel::mass, "total mass [kg]")
      .def_property_readonly("gravity", &RobotModel::gravity, "|g| [m/s^2], along -z world")
      .def_property_readonly("joint_names", &RobotModel::jointNames,
                             "non-root joint names; index i <-> q[7+i], v[6+i]")
      .def("joint_index", &RobotModel::jointIndex, py::arg("name"),
           "index i of a joint into q_joints / v_joints (q[7+i], v[6+i]); ValueError if absent")
      .def_property_readonly("contact_frames", &RobotModel::contactFrames, "contact frame names, in order k")
      .def_property_readonly(
          "contact_frame_ids",
          [](const RobotModel& r) { return std::vector<std::size_t>(r.contactFrameIds()); },
          "Pinocchio frame ids of the contact frames")
      .def("frame_id", &RobotModel::frameId, py::arg("name"), "Pinocchio frame id by name; ValueError if absent")
      .def_property_readonly("num_frames", &RobotModel::numFrames, "number of Pinocchio frames")
      .def("frame_name", &RobotModel::frameName, py::arg("frame_id"), "name of a Pinocchio frame")
      .def("neutral_configuration", &RobotModel::neutralConfiguration,
           "q with the base at the origin, identity orientation (quat x,y,z,w = 0,0,0,1), joints at 0")
      .def_property_readonly(
          "joint_lower_limits", [](const RobotModel& r) { return VecX(r.jointLowerLimits()); },
          "URDF lower position limits [rad], joint order")
      .def_property_readonly(
          "joint_upper_limits", [](const RobotModel& r) { return VecX(r.jointUpperLimits()); },
          "URDF upper position limits [rad], joint order")
      .def_property_readonly(
          "joint_velocity_limits", [](const RobotModel& r) { return VecX(r.jointVelocityLimits()); },
          "URDF velocity limits [rad/s], joint order")
      .def_property_readonly(
          "joint_effort_limits", [](const RobotModel& r) { return VecX(r.jointEffortLimits()); },
          "URDF effort limits [N m], joint order")
      .def_property_readonly(
          "joint_armature", [](const RobotModel& r) { return VecX(r.jointArmature()); },
          "armature per joint [kg m^2], joint order")
      .def("__repr__", [](const RobotModel& r) {
        return "<poise.RobotModel nq=" + std::to_string(r.nq()) + " nv=" + std::to_string(r.nv()) +
               " mass=" + std::to_string(r.mass()) + " kg, " + std::to_string(r.contactFrames().size()) +
               " contact frame(s)>";
      });

  // ------------------------------------------------------- FloatingBaseDynamics
  using FBD = FloatingBaseDynamics;
  py::class_<FBD>(m, "FloatingBaseDynamics",
                  (std::string("Per-tick floating-base and centroidal dynamics at (q, v):\n"
                               "  M(q) qdd + C(q, v) v + g(q) = B tau + J_c^T f_c,\n"
                               "  h_G = A_G v = [linear (kg m/s); angular about the CoM (kg m^2/s)] in world axes,\n"
                               "  hdot_G = A_G vdot + Adot_G v.\n"
                               "Call update(q, v) then read the accessors (numpy copies). Keeps a reference to the\n"
                               "model (kept alive).\n\n") +
                   kCoordinates)
                      .c_str())
      .def(py::init<const RobotModel&>(), py::arg("model"), py::keep_alive<1, 2>())
      .def_property_readonly("model", &FBD::model, py::return_value_policy::reference_internal)
      .def(
          "update",
          [](FBD& d, const py::object& q, const py::object& v) {
            const auto [qq, vv] = toState(d, q, v);
            d.update(qq, vv);
          },
          py::arg("q"), py::arg("v"),
          "Compute everything at (q (nq,), v (nv,)); see the class docstring. ValueError on wrong sizes or a\n"
          "base quaternion q[3:7] that is not normalised (tolerance 1e-6).")
      .def(
          "update_centroidal",
          [](FBD& d, const py::object& q, const py::object& v) {
            const auto [qq, vv] = toState(d, q, v);
            d.updateCentroidal(qq, vv);
          },
          py::arg("q"), py::arg("v"),
          "Compute only the CoM and centroidal quantities (com_*, centroidal_*); the rest keep their values.")
      .def("mass_matrix", [](const FBD& d) { return MatX(d.massMatrix()); },
           "M(q) (nv, nv), symmetric, armature included [kg, kg m, kg m^2]")
      .def("nonlinear_effects", [](const FBD& d) { return VecX(d.nonlinearEffects()); },
           "C(q, v) v + g(q) (nv,) [N, N m], in v coordinates")
      .def("gravity_torque", [](const FBD& d) { return VecX(d.gravityTorque()); }, "g(q) (nv,) [N, N m]")
      .def("com_position", [](const FBD& d) { return Vec3(d.comPosition()); }, "CoM (3,) [m], world")
      .def("com_velocity", [](const FBD& d) { return Vec3(d.comVelocity()); }, "CoM velocity (3,) [m/s], world")
      .def("com_jacobian", [](const FBD& d) { return Mat3X(d.comJacobian()); },
           "J_com (3, nv): pdot_com = J_com v, world axes")
      .def("centroidal_momentum_matrix", [](const FBD& d) { return Mat6X(d.centroidalMomentumMatrix()); },
           "A_G (6, nv): h_G = A_G v, [linear; angular about the CoM], world axes")
      .def("centroidal_momentum", [](const FBD& d) { return Vec6(d.centroidalMomentum()); },
           "h_G (6,) = [linear (kg m/s); angular about the CoM (kg m^2/s)], world axes")
      .def("centroidal_momentum_bias", [](const FBD& d) { return Vec6(d.centroidalMomentumBias()); },
           "Adot_G v (6,): hdot_G = A_G vdot + Adot_G v")
      .def(
          "contact_jacobian", [](const FBD& d, int k) { return Mat6X(d.contactJacobian(checkContact(d, k))); },
          py::arg("k"),
          "J (6, nv) of contact frame k, LOCAL_WORLD_ALIGNED: [v_origin (m/s); omega (rad/s)] = J v, world axes")
      .def(
          "contact_drift", [](const FBD& d, int k) { return Vec6(d.contactDrift(checkContact(d, k))); },
          py::arg("k"),
          "Jdot v (6,) of contact frame k: classical acceleration [m/s^2; rad/s^2] at vdot = 0, world axes")
      .def(
          "contact_position", [](const FBD& d, int k) { return Vec3(d.contactPosition(checkContact(d, k))); },
          py::arg("k"), "origin of contact frame k (3,) [m], world")
      .def(
          "contact_rotation", [](const FBD& d, int k) { return Mat3(d.contactRotation(checkContact(d, k))); },
          py::arg("k"), "R_world_contact (3, 3) of contact frame k")
      .def(
          "frame_position", [](const FBD& d, std::size_t id) { return Vec3(d.framePosition(checkFrame(d, id))); },
          py::arg("frame_id"), "origin of any Pinocchio frame (3,) [m], world (after update())")
      .def(
          "frame_rotation", [](const FBD& d, std::size_t id) { return Mat3(d.frameRotation(checkFrame(d, id))); },
          py::arg("frame_id"), "R_world_frame (3, 3) of any Pinocchio frame (after update())");

  // ------------------------------------------------------------------ ZMP / CoP
  m.attr("ZMP_MIN_NORMAL_FORCE") = kZmpMinNormalForce;
  m.def(
      "zmp_from_wrenches",
      [](const py::object& points, const py::object& forces, const py::object& torques, double z0) -> py::object {
        const std::vector<Vec3> p = toRows3(points, -1, "points");
        const auto n = static_cast<py::ssize_t>(p.size());
        const std::vector<Vec3> f = toRows3(forces, n, "forces");
        const std::vector<Vec3> t =
            torques.is_none() ? std::vector<Vec3>(p.size(), Vec3::Zero()) : toRows3(torques, n, "torques");
        std::vector<ContactWrench> w(p.size());
        for (std::size_t i = 0; i < w.size(); ++i) {
          w[i].p_world = p[i];
          w[i].force_world = f[i];
          w[i].torque_world = t[i];
        }
        Vec3 zmp;
        if (!zmpFromWrenches(w.data(), static_cast<int>(w.size()), z0, zmp)) return py::none();
        return py::cast(zmp);
      },
      py::arg("points"), py::arg("forces"), py::arg("torques") = py::none(), py::arg("z0") = 0.0,
      "ZMP on the plane z = z0 [m] (world) from N contact wrenches: points (N, 3) application points [m],\n"
      "forces (N, 3) [N] and torques (N, 3) [N m] about those points (None = zero), all in world axes.\n"
      "Returns array (3,) = [x, y, z0], or None when the total normal force is below ZMP_MIN_NORMAL_FORCE.");
  m.def(
      "cop_from_sensor_wrench",
      [](const py::object& p_sensor_sole, const py::object& force, const py::object& torque) -> py::object {
        Vec2 cop;
        if (!copFromSensorWrench(toVec3(p_sensor_sole, "p_sensor_sole"), toVec3(force, "force"),
                                 toVec3(torque, "torque"), cop))
          return py::none();
        return py::cast(cop);
      },
      py::arg("p_sensor_sole"), py::arg("force"), py::arg("torque"),
      "CoP (2,) [m] of one foot in its sole frame (z up, sole plane z = 0) from the ground-reaction wrench\n"
      "measured at an F/T sensor at p_sensor_sole (3,) [m, sole frame]; force (3,) [N] and torque (3,) [N m]\n"
      "about the sensor origin, in sole axes. None when force[2] < ZMP_MIN_NORMAL_FORCE.");
  m.def(
      "moment_about_com",
      [](const py::object& p_zmp, const py::object& p_com, const py::object& f) {
        return Vec3(momentAboutCom(toVec3(p_zmp, "p_zmp"), toVec3(p_com, "p_com"), toVec3(f, "f")));
      },
      py::arg("p_zmp"), py::arg("p_com"), py::arg("f"),
      "tau_c = (p_zmp - p_com) x f (3,) [N m]: moment about the CoM of the resultant ground force f (3,) [N]\n"
      "applied at the ZMP; p_zmp, p_com (3,) [m], world.");
}

}  // namespace poise::bindings
