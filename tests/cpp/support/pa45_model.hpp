// pa45 for the C++ tests: its control model (URDF generated at build time from
// the Python description, path in POISE_PA45_URDF) and its nominal stance.
#pragma once

#include <fstream>
#include <sstream>

#include "poise/control/wbc/whole_body_qp.hpp"
#include "poise/dynamics/floating_base_dynamics.hpp"
#include "poise/model/robot_model.hpp"

namespace poise::test {

inline const RobotModel& pa45Model() {
  static const RobotModel model = [] {
    std::ifstream f(POISE_PA45_URDF);
    std::stringstream ss;
    ss << f.rdbuf();
    RobotModelOptions opt;
    opt.contact_frames = {"left_sole", "right_sole"};
    return RobotModel::fromUrdf(ss.str(), opt);
  }();
  return model;
}

/// pa45's WBC configuration (as poise.robots.pa45().wbc_config() sets it).
inline WbcConfig pa45WbcConfig() {
  constexpr double kPi = 3.14159265358979323846;
  WbcConfig c;
  c.ankles[0] = {"left_ankle_roll", "left_ankle_pitch", 60.0};
  c.ankles[1] = {"right_ankle_roll", "right_ankle_pitch", 60.0};
  c.knees = {{"left_knee", 0.36, 0.36, 30.0 * kPi / 180.0}, {"right_knee", 0.36, 0.36, 30.0 * kPi / 180.0}};
  return c;
}

/// Nominal stance: all joints 0 (knees flexed by construction), soles on z = 0.
struct Pa45Stance {
  VecX q, v;
  Pa45Stance() {
    const RobotModel& m = pa45Model();
    q = m.neutralConfiguration();
    v = VecX::Zero(m.nv());
    FloatingBaseDynamics dyn(m);
    dyn.update(q, v);
    q[2] = -dyn.contactPosition(0).z();
  }
};

}  // namespace poise::test
