#include "poise/control/gmc/gmc_pd_law.hpp"

#include <cmath>

#include "poise/common/config_error.hpp"

namespace poise::gmc {

void GmcPdConfig::validate() const { checkRanges("GmcPdConfig", *this); }

GmcPdLaw::GmcPdLaw(const GmcPdConfig& config, const GlobalBody& body, double cm_height)
    : config_((config.validate(), config)), body_(body) {
  requireConfig(body.mass > 0.0, "GmcPdLaw", "mass", body.mass, "> 0 kg");
  requireConfig(body.gravity > 0.0, "GmcPdLaw", "gravity", body.gravity, "> 0 m/s^2");
  requireConfig(cm_height > 0.0, "GmcPdLaw", "cm_height", cm_height, "> 0 m");
  omega0_ = std::sqrt(body.gravity / cm_height);
}

GmcPdOutput GmcPdLaw::compute(const GlobalState& s, const GlobalTargets& t, const Vec3& external_force) const {
  GmcPdOutput out;
  if (!s.cm.allFinite() || !s.momentum.allFinite() || !s.spin.allFinite() || !s.excursion.allFinite() ||
      !s.inertia.allFinite() || !t.cm.allFinite() || !t.momentum.allFinite() || !t.momentum_rate.allFinite() ||
      !t.excursion.allFinite() || !t.spin.allFinite() || !t.spin_rate.allFinite() || !external_force.allFinite()) {
    out.status = GmcPdStatus::kNonFinite;
    return out;
  }
  const double m = body_.mass;
  // ĝ: the effective gravity's direction (§II-C); a (nearly) vanishing one falls back to the world vertical.
  const Vec3 g_eff = Vec3(0.0, 0.0, -body_.gravity) - t.momentum_rate / m - external_force / m;
  const double g_norm = g_eff.norm();
  out.status = GmcPdStatus::kOk;
  Vec3 down = -Vec3::UnitZ();
  if (g_norm >= 1e-6 * body_.gravity)
    down = g_eff / g_norm;
  else
    out.status = GmcPdStatus::kNoEffectiveGravity;
  out.vertical = -down;
  const Mat3 pv = down * down.transpose();
  const Mat3 ph = Mat3::Identity() - pv;

  const double w_rh = config_.rotation_horizontal_frequency * omega0_;
  const double w_rv = config_.rotation_vertical_frequency * omega0_;
  const double w_th = config_.translation_horizontal_frequency * omega0_;
  const double w_tv = config_.translation_vertical_frequency * omega0_;

  // Eq. 3 with eq. 4: the horizontal targets of θ and L (and so of L̇) are zero.
  const Vec3 theta_h = ph * s.excursion;
  const Vec3 dtheta_v = pv * (s.excursion - t.excursion);
  const Vec3 spin_h = ph * s.spin;
  const Vec3 dspin_v = pv * (s.spin - t.spin);
  const double inertia_v = down.dot(s.inertia * down);
  const Vec3 tau = pv * t.spin_rate - w_rh * w_rh * (ph * (s.inertia * theta_h)) - w_rv * w_rv * inertia_v * dtheta_v -
                   2.0 * config_.rotation_horizontal_damping * w_rh * spin_h -
                   2.0 * config_.rotation_vertical_damping * w_rv * dspin_v;

  // Eq. 2b.
  const Vec3 dr = s.cm - t.cm, dp = s.momentum - t.momentum;
  const Vec3 force = t.momentum_rate - m * (w_th * w_th * (ph * dr) + w_tv * w_tv * (pv * dr)) -
                     2.0 * (config_.translation_horizontal_damping * w_th * (ph * dp) +
                            config_.translation_vertical_damping * w_tv * (pv * dp));
  out.forcing.segment<3>(kTorque) = tau;
  out.forcing.segment<3>(kForce) = force;
  if (!out.forcing.allFinite()) {
    out.forcing.setZero();
    out.status = GmcPdStatus::kNonFinite;
  }
  return out;
}

}  // namespace poise::gmc
