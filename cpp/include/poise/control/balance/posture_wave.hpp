// PostureWave — a joint-space motion added to the posture references (MAHRU-R §V:
// walking "with greeting motion", an arm waving while the legs walk). Each listed
// joint moves to its offset and oscillates about it:
//     q_ref += s(t) (offset + amplitude sin(2π f (t − t₀))),  t ≥ t₀,
// s a smooth ramp (3τ² − 2τ³, τ = (t − t₀)/ramp) from 0 to 1 over `ramp` seconds, with
// its rate added to the posture's velocity reference. The whole-body controller takes
// it as an embedded motion (the embedded-motion CoM Jacobian, or the torque WBC's
// posture task) and keeps the balance with the legs.
//
// Model/Data: the joints are resolved at construction (throws naming an unknown one);
// apply() is RT-safe.
#pragma once

#include "poise/common/fields.hpp"
#include "poise/common/types.hpp"
#include "poise/model/robot_model.hpp"

#include <string>
#include <vector>

namespace poise {

struct PostureWaveConfig {
  std::vector<std::string> joints;   ///< control-model joint names; empty: no wave
  VecX offset;                       ///< per joint [rad]: where it waves about
  VecX amplitude;                    ///< per joint [rad]
  double frequency{1.0};             ///< [Hz]
  double start{1.0};                 ///< t₀ after the controller's activation [s]
  double ramp{1.0};                  ///< [s]

  template <class V>
  static void fields(V& v) {
    using C = PostureWaveConfig;
    v("joints", &C::joints, field::any(), "", "the waving joints (control-model names); empty: none");
    v("offset", &C::offset, field::any(), "rad", "per joint: the angle it waves about, added to its posture");
    v("amplitude", &C::amplitude, field::any(), "rad", "per joint: the wave's amplitude");
    v("frequency", &C::frequency, field::in(0.0, 5.0, "in [0, 5] Hz"), "Hz", "the wave's frequency");
    v("start", &C::start, field::nonNegative(">= 0"), "s", "when the motion starts, after the controller's activation");
    v("ramp", &C::ramp, field::positive("> 0"), "s", "the ramp into the motion");
  }
  void validate() const;  ///< throws std::invalid_argument naming the field
};

class PostureWave {
 public:
  /// Throws std::invalid_argument on a bad config or an unknown joint (naming it).
  PostureWave(const RobotModel& model, const PostureWaveConfig& config);

  bool empty() const { return joints_.empty(); }
  /// Adds the motion at time t [s] after activation to q_posture, v_posture (joint order,
  /// sized numJoints(); other sizes: untouched). RT-safe.
  void apply(double t, VecX& q_posture, VecX& v_posture) const;

 private:
  PostureWaveConfig config_;
  std::vector<int> joints_;
};

}  // namespace poise
