#include "poise/control/actuation/admittance_torque_tracking.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "poise/common/config_error.hpp"

namespace poise {

void AdmittanceConfig::validate() const { checkRanges("AdmittanceConfig", *this); }

AdmittanceTorqueTracking::AdmittanceTorqueTracking(const AdmittanceConfig& config, const VecX& servo_kp,
                                                   const VecX& servo_kd, const VecX& effort_limit, double dt,
                                                   const VecX& transmission_stiffness)
    : kp_(servo_kp), kdv_(servo_kd), limit_(effort_limit), dt_(dt) {
  config.validate();
  const auto n = servo_kp.size();
  if (servo_kd.size() != n || effort_limit.size() != n)
    throw std::invalid_argument("AdmittanceTorqueTracking: servo_kp, servo_kd and effort_limit have sizes " +
                                std::to_string(n) + ", " + std::to_string(servo_kd.size()) + ", " +
                                std::to_string(effort_limit.size()) + ": expected one value per actuator each");
  requireConfig(dt > 0.0, "AdmittanceTorqueTracking", "dt", dt, "> 0 s");
  if (transmission_stiffness.size() != 0 && transmission_stiffness.size() != n)
    throw std::invalid_argument("AdmittanceTorqueTracking: transmission_stiffness has " +
                                std::to_string(transmission_stiffness.size()) + " values: expected " +
                                std::to_string(n) + " (one per actuator) or none (rigid)");
  compliance_.setZero(n);
  for (Eigen::Index i = 0; i < transmission_stiffness.size(); ++i) {
    const double k = transmission_stiffness[i];
    requireConfig(k >= 0.0, "AdmittanceTorqueTracking", ("transmission_stiffness[" + std::to_string(i) + "]").c_str(),
                  k, ">= 0 N·m/rad (0: rigid)");
    if (k > 0.0) compliance_[i] = 1.0 / k;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::string k = "[" + std::to_string(i) + "]";
    requireConfig(kp_[i] > 0.0, "AdmittanceTorqueTracking", ("servo_kp" + k).c_str(), kp_[i], "> 0 N·m/rad");
    requireConfig(kdv_[i] >= 0.0, "AdmittanceTorqueTracking", ("servo_kd" + k).c_str(), kdv_[i], ">= 0 N·m·s/rad");
    requireConfig(limit_[i] > 0.0, "AdmittanceTorqueTracking", ("effort_limit" + k).c_str(), limit_[i], "> 0 N·m");
  }
  ks_ = config.stiffness_scale * kp_;
  kd_adm_ = config.desired_scale * kp_;
  bd_ = config.damping_time * kd_adm_;
  feedforward_ = config.feedforward;
  theta_d_.setZero(n);
  desired_prev_.setZero(n);
  correction_.setZero(n);
  tau_prev_.setZero(n);
}

double AdmittanceTorqueTracking::servoLaw(int i, double theta, double theta_dot) const {
  return std::clamp(kp_[i] * (theta_d_[i] - theta) - kdv_[i] * theta_dot, -limit_[i], limit_[i]);
}

void AdmittanceTorqueTracking::servoTorque(const VecX& theta, const VecX& theta_dot, VecX& tau) const {
  for (int i = 0; i < size(); ++i) {
    const double t = primed_ ? servoLaw(i, theta[i], theta_dot[i]) : 0.0;
    tau[i] = std::isfinite(t) ? t : 0.0;
  }
}

void AdmittanceTorqueTracking::update(const VecX& tau_desired, const VecX& tau_measured, const VecX& theta,
                                      const VecX& theta_dot, VecX& position) {
  for (int i = 0; i < size(); ++i) {
    const double td = tau_desired[i], tm = tau_measured[i], q = theta[i], qd = theta_dot[i];
    const bool finite = std::isfinite(td) && std::isfinite(tm) && std::isfinite(q) && std::isfinite(qd);
    double next = theta_d_[i];
    const double inverse = q + (td + kdv_[i] * qd) / kp_[i];  // the servo's law solved for τ_d
    if (!primed_) {
      next = finite ? inverse : (std::isfinite(q) ? q : 0.0);
      tau_prev_[i] = finite ? tm : 0.0;
      desired_prev_[i] = finite ? td : 0.0;
      correction_[i] = 0.0;
    } else if (finite && feedforward_) {
      // the torque measured now is the outcome of the last command: its error is the model's
      const double reach0 = limit_[i] / kp_[i];
      correction_[i] = std::clamp(correction_[i] + (desired_prev_[i] - tm) / (kd_adm_[i] + bd_[i] / dt_), -reach0,
                                  reach0);
      next = inverse + correction_[i];
      if (compliance_[i] > 0.0) {  // the spring's further deflection to τ_d
        next += (td - servoLaw(i, q, qd)) * compliance_[i];
      }
      desired_prev_[i] = td;
    } else if (finite) {
      const double tau_rate = (tm - tau_prev_[i]) / dt_;
      next += (td - tm + bd_[i] / ks_[i] * tau_rate) / (kd_adm_[i] + bd_[i] / dt_);
      tau_prev_[i] = tm;
    }
    if (finite) {  // where the servo saturates, the reference goes no further
      const double reach = (limit_[i] + kdv_[i] * std::abs(qd)) / kp_[i];
      next = std::clamp(next, q - reach, q + reach);
    }
    theta_d_[i] = next;
  }
  primed_ = true;
  position = theta_d_;
}

}  // namespace poise
