// poise._core — the base-state EKF (EkfConfig, FootKinematics, BaseStateEkf).
// IMU samples are passed as (gyro, accel) arrays, IMU frame.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "fields_binding.hpp"
#include "poise/estimation/base_state_ekf.hpp"

namespace py = pybind11;

namespace poise::bindings {

namespace {
ImuSample imuOf(const Vec3& gyro, const Vec3& accel) {
  ImuSample s;
  s.gyro = gyro;
  s.accel = accel;
  return s;
}
}  // namespace

void expose_estimation(py::module_& m) {
  py::class_<ContactDetectorConfig> contact(m, "ContactDetectorConfig", "F/T normal-force contact detection with hysteresis");
  contact.def(py::init<>());
  defFields(contact);

  py::class_<EkfConfig> cfg(m, "EkfConfig", "Noise model and initial covariance of the base-state EKF");
  cfg.def(py::init<>());
  defFields(cfg);
  cfg.def("validate", &EkfConfig::validate, "raises ValueError naming the field, value and valid range");

  py::class_<FootKinematics>(m, "FootKinematics", "Leg kinematics of one foot: contact point in the base frame")
      .def(py::init([](const Vec3& p, const Mat3& cov, bool valid) { return FootKinematics{p, cov, valid}; }),
           py::arg("p_foot_base") = Vec3::Zero(), py::arg("cov") = Mat3::Identity() * 1e-6, py::arg("valid") = true)
      .def_readwrite("p_foot_base", &FootKinematics::p_foot_base)
      .def_readwrite("cov", &FootKinematics::cov)
      .def_readwrite("valid", &FootKinematics::valid);

  py::enum_<EkfResult>(m, "EkfResult")
      .value("ok", EkfResult::kOk)
      .value("not_initialized", EkfResult::kNotInitialized)
      .value("rejected_input", EkfResult::kRejectedInput)
      .value("numerical_failure", EkfResult::kNumericalFailure);

  py::class_<BaseStateEkf>(m, "BaseStateEkf", "Error-state EKF: IMU prediction, leg-kinematics updates (RT-safe per tick)")
      .def(py::init<const EkfConfig&>(), py::arg("config") = EkfConfig{})
      .def("reset", &BaseStateEkf::reset, py::arg("p_base_world"), py::arg("R_world_base"), py::arg("v_base_world"),
           py::arg("p_foot_world"), py::arg("gyro_bias") = Vec3::Zero(), py::arg("accel_bias") = Vec3::Zero(),
           py::arg("in_contact") = BaseStateEkf::FootFlags{true, true})
      .def(
          "initialize_standing",
          [](BaseStateEkf& e, const Vec3& gyro, const Vec3& accel, const BaseStateEkf::FootMeasurements& feet,
             double ground_height, const Vec2& xy) { return e.initializeStanding(imuOf(gyro, accel), feet, ground_height, xy); },
          py::arg("gyro"), py::arg("accel"), py::arg("feet"), py::arg("ground_height") = 0.0,
          py::arg("x_y_base") = Vec2::Zero())
      .def(
          "step",
          [](BaseStateEkf& e, const Vec3& gyro, const Vec3& accel, double dt, const BaseStateEkf::NormalForces& fz,
             const BaseStateEkf::FootMeasurements& feet) { return e.step(imuOf(gyro, accel), dt, fz, feet); },
          py::arg("gyro"), py::arg("accel"), py::arg("dt"), py::arg("normal_force"), py::arg("feet"),
          "detect contacts → predict → update: one tick")
      .def_property_readonly("position", &BaseStateEkf::position, "p_base_world [m]")
      .def_property_readonly("velocity", &BaseStateEkf::velocity, "v_base_world [m/s]")
      .def_property_readonly("rotation", &BaseStateEkf::rotation, "R_world_base")
      .def_property_readonly("angular_velocity", &BaseStateEkf::angularVelocity, "bias-corrected, base frame [rad/s]")
      .def_property_readonly("gyro_bias", &BaseStateEkf::gyroBias)
      .def_property_readonly("accel_bias", &BaseStateEkf::accelBias)
      .def("foot_position", &BaseStateEkf::footPosition, py::arg("i"))
      .def("in_contact", &BaseStateEkf::inContact, py::arg("i"))
      .def_property_readonly("covariance", &BaseStateEkf::covariance);
}

}  // namespace poise::bindings
