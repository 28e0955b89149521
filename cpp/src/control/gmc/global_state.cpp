#include "poise/control/gmc/global_state.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

namespace poise::gmc {

namespace {
bool symmetricFinite(const Mat3& m) {
  if (!m.allFinite()) return false;
  const double scale = m.cwiseAbs().maxCoeff();
  return (m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale;
}
}  // namespace

bool wholeBodyAngularVelocity(const Mat3& inertia, const Vec3& spin, Vec3& omega) {
  if (!spin.allFinite() || !symmetricFinite(inertia)) return false;
  const Eigen::LLT<Mat3> llt(inertia);
  if (llt.info() != Eigen::Success) return false;
  const Vec3 w = llt.solve(spin);
  if (!w.allFinite()) return false;
  omega = w;
  return true;
}

void AngularExcursion::reset(const Vec3& theta0) {
  theta_ = theta0.allFinite() ? theta0 : Vec3::Zero();
  omega_prev_.setZero();
  started_ = false;
}

bool AngularExcursion::update(const Vec3& omega, double dt) {
  if (!omega.allFinite() || !(dt > 0.0) || !std::isfinite(dt)) return false;
  // Trapezoid between the ticks; the first tick after a reset has no previous rate and takes its own.
  const Vec3 mean = started_ ? Vec3(0.5 * (omega_prev_ + omega)) : omega;
  theta_ += mean * dt;
  omega_prev_ = omega;
  started_ = true;
  return true;
}

void AngularExcursion::decay(const Vec3& toward, double factor) {
  if (!toward.allFinite() || !(factor >= 0.0 && factor <= 1.0)) return;
  theta_ = toward + factor * (theta_ - toward);
}

bool PrincipalAxes::decompose(const Mat3& inertia, Mat3& axes, Vec3& moments) const {
  if (!symmetricFinite(inertia)) return false;
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(inertia);  // fixed size: no allocation; ascending eigenvalues
  if (eig.info() != Eigen::Success) return false;
  axes = eig.eigenvectors();
  moments = eig.eigenvalues();
  return axes.allFinite() && moments.allFinite();
}

bool PrincipalAxes::reset(const Mat3& inertia) {
  Mat3 axes;
  Vec3 moments;
  if (!decompose(inertia, axes, moments)) return false;
  axes.col(2) = axes.col(0).cross(axes.col(1));  // right-handed
  axes_ = axes;
  reference_ = axes;
  moments_ = moments;
  angles_.setZero();
  initialized_ = true;
  return true;
}

bool PrincipalAxes::update(const Mat3& inertia) {
  if (!initialized_) return false;
  Mat3 axes;
  Vec3 moments;
  if (!decompose(inertia, axes, moments)) return false;
  // Each axis keeps the sign of its previous value; the third completes a right-handed frame (which then also
  // agrees with its previous value, up to the motion of one tick).
  for (int i = 0; i < 2; ++i)
    if (axes.col(i).dot(axes_.col(i)) < 0.0) axes.col(i) = -axes.col(i);
  axes.col(2) = axes.col(0).cross(axes.col(1));
  axes_ = axes;
  moments_ = moments;
  const Eigen::AngleAxisd rotation(Mat3(axes_ * reference_.transpose()));
  angles_ = rotation.angle() * rotation.axis();
  if (!angles_.allFinite()) angles_.setZero();
  return true;
}

}  // namespace poise::gmc
