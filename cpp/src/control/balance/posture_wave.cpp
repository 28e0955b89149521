#include "poise/control/balance/posture_wave.hpp"

#include "poise/common/config_error.hpp"

#include <cmath>
#include <stdexcept>

namespace poise {

void PostureWaveConfig::validate() const {
  checkRanges("PostureWaveConfig", *this);
  const auto n = static_cast<Eigen::Index>(joints.size());
  for (const auto& [name, values] : {std::pair<const char*, const VecX*>{"offset", &offset}, {"amplitude", &amplitude}}) {
    if (values->size() != n)
      throw std::invalid_argument("PostureWaveConfig." + std::string(name) + " has " + std::to_string(values->size()) +
                                  " values: expected one per joint (" + std::to_string(n) + ")");
    for (Eigen::Index i = 0; i < n; ++i)
      requireConfigRange("PostureWaveConfig", (std::string(name) + "[" + joints[static_cast<std::size_t>(i)] + "]").c_str(),
                         (*values)[i], -3.2, 3.2, "in [-3.2, 3.2] rad");
  }
}

PostureWave::PostureWave(const RobotModel& model, const PostureWaveConfig& config) : config_((config.validate(), config)) {
  for (const std::string& name : config.joints) joints_.push_back(model.jointIndex(name));  // throws naming it
}

void PostureWave::apply(double t, VecX& q_posture, VecX& v_posture) const {
  const double tau = (t - config_.start) / config_.ramp;
  if (joints_.empty() || !(tau > 0.0)) return;
  const double r = std::min(tau, 1.0);
  const double s = r * r * (3.0 - 2.0 * r);
  const double s_dot = tau < 1.0 ? 6.0 * r * (1.0 - r) / config_.ramp : 0.0;
  const double w = 2.0 * M_PI * config_.frequency;
  const double phase = w * (t - config_.start);
  const bool rates = v_posture.size() == q_posture.size();
  for (std::size_t k = 0; k < joints_.size(); ++k) {
    const int j = joints_[k];
    if (j >= q_posture.size()) continue;
    const auto i = static_cast<Eigen::Index>(k);
    const double shape = config_.offset[i] + config_.amplitude[i] * std::sin(phase);
    q_posture[j] += s * shape;
    if (rates) v_posture[j] += s_dot * shape + s * config_.amplitude[i] * w * std::cos(phase);
  }
}

}  // namespace poise
