#include "poise/control/walking/zmp_model_feedforward.hpp"

#include <cmath>

namespace poise {

bool effectivePendulum(double lambda, double p, double x_s, double x_e, double t, double T, double& x, double& v,
                       double& acc) {
  if (!(lambda > 0.0) || !(T > 1e-6) || !std::isfinite(lambda) || !std::isfinite(T)) return false;
  const double s = std::sinh(lambda * T);
  const double u = x_s - p, w = x_e - p;
  x = p + (u * std::sinh(lambda * (T - t)) + w * std::sinh(lambda * t)) / s;
  v = lambda * (-u * std::cosh(lambda * (T - t)) + w * std::cosh(lambda * t)) / s;
  acc = lambda * lambda * (x - p);
  return true;
}

void zmpModelCompensation(const ZmpModel& model, double yaw, const Vec2& p, const Vec2& c_start, const Vec2& c_end,
                          double t, double T, const Vec2& c, const Vec2& v, const Vec2& acc, Vec2& dp, Vec2& dv,
                          Vec2& da) {
  dp.setZero();
  dv.setZero();
  da.setZero();
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  // into the heading frame (x along the feet, y across), about the ZMP
  const auto in = [&](const Vec2& w) { return Vec2(cy * w.x() + sy * w.y(), -sy * w.x() + cy * w.y()); };
  const Vec2 us = in(c_start - p), ue = in(c_end - p), uc = in(c - p), uv = in(v), ua = in(acc);
  Vec2 hp = Vec2::Zero(), hv = Vec2::Zero(), ha = Vec2::Zero();
  const double a[2] = {model.a_sagittal, model.a_lateral}, b[2] = {model.b_sagittal, model.b_lateral};
  for (int i = 0; i < 2; ++i) {
    if (!(b[i] > 0.0) || !(a[i] > 0.0)) continue;
    double x = 0.0, xv = 0.0, xa = 0.0;
    if (!effectivePendulum(std::sqrt(a[i] / b[i]), 0.0, us[i], ue[i], t, T, x, xv, xa)) continue;
    hp[i] = x - uc[i];
    hv[i] = xv - uv[i];
    ha[i] = xa - ua[i];
  }
  const auto out = [&](const Vec2& h) { return Vec2(cy * h.x() - sy * h.y(), sy * h.x() + cy * h.y()); };
  dp = out(hp);
  dv = out(hv);
  da = out(ha);
  if (!dp.allFinite() || !dv.allFinite() || !da.allFinite()) {
    dp.setZero();
    dv.setZero();
    da.setZero();
  }
}

}  // namespace poise
