#include "poise/control/gmc/global_motion_control.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "poise/common/config_error.hpp"

namespace poise::gmc {

void GmcConfig::validate() const {
  checkRanges("GmcConfig", *this);
  validateNested("GmcConfig", "pd", pd);
  validateNested("GmcConfig", "potential", potential);
}

const char* toString(GmcStatus s) {
  switch (s) {
    case GmcStatus::kOk: return "ok";
    case GmcStatus::kNoSupportBase: return "no support base (V_SB off)";
    case GmcStatus::kDegraded: return "degraded (world vertical, or the iteration cap)";
    case GmcStatus::kFallback: return "fallback (non-finite input or solution)";
  }
  return "?";
}

GlobalMotionControl::GlobalMotionControl(const GmcConfig& config, const GlobalBody& body, double cm_height,
                                         double dt)
    : config_((config.validate(), config)),
      body_(body),
      cm_height_(cm_height),
      dt_(dt),
      law_(config.pd, body, cm_height),
      potential_(config.potential, body, cm_height) {
  requireConfig(dt > 0.0 && std::isfinite(dt), "GlobalMotionControl", "dt", dt, "a finite value > 0 s");
}

bool GlobalMotionControl::reset(double cm_height) {
  excursion_.reset();
  tick_ = GmcTick{};
  if (!(std::isfinite(cm_height) && cm_height > 0.0)) return false;
  cm_height_ = cm_height;
  law_ = GmcPdLaw(config_.pd, body_, cm_height);
  potential_ = GmcPotential(config_.potential, body_, cm_height);
  return true;
}

const GmcTick& GlobalMotionControl::update(const GmcMeasurement& m, const GlobalTargets& target,
                                           const SupportBase& base) {
  GmcTick& t = tick_;
  // ω = I⁻¹ L and θ = ∫ ω dt; a bad inertia keeps the last ω (the excursion does not jump).
  Vec3 omega;
  if (wholeBodyAngularVelocity(m.inertia, m.spin, omega)) {
    t.omega = omega;
    excursion_.update(omega, dt_);
  }
  excursion_.decay(target.excursion, std::exp(-config_.excursion_leak * law_.pendulumFrequency() * dt_));
  t.excursion = excursion_.value();
  GlobalState s;
  s.cm = m.cm;
  s.momentum = body_.mass * m.cm_velocity;
  s.spin = m.spin;
  s.excursion = t.excursion;
  s.inertia = 0.5 * (m.inertia + m.inertia.transpose());
  const GmcPdOutput pd = law_.compute(s, target);
  if (pd.status == GmcPdStatus::kNonFinite || !std::isfinite(m.ground_z)) {
    t.status = GmcStatus::kFallback;
    t.desired.setZero();
    t.forcing.setZero();
    t.zmp = m.cm.allFinite() ? Vec2(m.cm.head<2>()) : Vec2::Zero();
    t.iterations = 0;
    return t;
  }
  t.desired = pd.forcing;
  potential_.setState(m.cm, m.ground_z);
  potential_.setDesired(pd.forcing);
  potential_.setSupportBase(base);
  const GmcSolution sol = potential_.minimize();
  t.iterations = sol.iterations;
  if (sol.status == GmcSolveStatus::kNonFinite || !sol.forcing.allFinite()) {
    t.status = GmcStatus::kFallback;
    t.forcing.setZero();
    t.zmp = m.cm.head<2>();
    return t;
  }
  t.forcing = sol.forcing;
  t.zmp = sol.zmp.zmp;
  if (sol.status == GmcSolveStatus::kNoSupportBase)
    t.status = GmcStatus::kNoSupportBase;
  else if (sol.status != GmcSolveStatus::kConverged || pd.status != GmcPdStatus::kOk)
    t.status = GmcStatus::kDegraded;
  else
    t.status = GmcStatus::kOk;
  return t;
}

}  // namespace poise::gmc
