// ClosedLoopSimulation — the BalanceController driving the simulated robot at
// 1 kHz, all in C++ (no Python per tick): read sensors → controller tick →
// apply command → mj_step. Pushes are external forces on a body for a time
// window. Ground truth is used only for evaluation (the summary and the log),
// never by the controller.
#pragma once

#include "poise/common/robot_io.hpp"
#include "poise/control/balance/balance_controller.hpp"
#include "poise/sim/mujoco_robot.hpp"

#include <string>
#include <vector>

namespace poise {
using sim::MujocoRobot;

struct Push {
  Vec3 force_world{Vec3::Zero()};  ///< [N]
  double start{0.0};               ///< [s]
  double duration{0.1};            ///< [s]
};

/// "Fell" criteria, evaluated every tick on ground truth.
struct FallCriteria {
  double min_base_height{0.55};    ///< pelvis origin below this [m] → fell
  double max_tilt{0.7};            ///< pelvis tilt from vertical above this [rad] → fell
  bool non_foot_contact{true};     ///< any non-sole geom touching the floor → fell
};

/// Per-tick log, columns of length `ticks` (filled up to `size`).
struct ClosedLoopLog {
  int size{0};
  VecX time;
  Mat3X base_position_true, base_position_est;
  Mat3X base_velocity_true, base_velocity_est;   ///< world [m/s]
  VecX orientation_error;                         ///< angle of R_estᵀ R_true [rad]
  Mat3X com_true, com_ref;
  Mat3X zmp;                                      ///< from the WBC wrenches
  Mat3X capture_point;                            ///< rows: x, y, margin to the support polygon [m]
  VecX energy;                                    ///< energy fall indicator E [J] (> 0: fall predicted)
  VecX tick_us;                                   ///< controller tick compute time [µs]
  VecX qp_iterations;
  VecX status;                                    ///< ControllerStatus as a number
  MatX command;                                   ///< actuator torques (num_actuators × ticks)

  void resize(int ticks, int num_actuators);
};

struct ClosedLoopSummary {
  bool fell{false};
  std::string fall_reason;
  double duration_s{0.0};          ///< simulated time actually run
  double wall_s{0.0};
  double realtime_factor{0.0};     ///< simulated / wall time
  double tick_us_median{0.0}, tick_us_p99{0.0};
  long qp_failures{0};
  long damping_ticks{0};
  double estimator_velocity_rmse_mps{0.0};
  double estimator_orientation_rmse_deg{0.0};
  double com_drift_mm{0.0};        ///< |CoM(end) − CoM(start)| [mm]
  double min_capture_point_margin_m{0.0};  ///< smallest margin of the capture point [m]
  double max_energy_J{0.0};        ///< largest energy indicator [J]
  bool fall_predicted{false};      ///< the energy indicator was > 0 at some tick
};

class ClosedLoopSimulation {
 public:
  ClosedLoopSimulation(MujocoRobot& robot, BalanceController& controller, FallCriteria fall = {});

  /// Activates the controller on the robot's first frame (settling the robot in
  /// its nominal stance), then runs `duration` seconds. Stops early on a fall.
  /// `log` (optional) is resized here (not RT; the loop itself does not allocate).
  ClosedLoopSummary run(double duration, const std::vector<Push>& pushes, ClosedLoopLog* log = nullptr);

 private:
  MujocoRobot& robot_;
  BalanceController& controller_;
  FallCriteria fall_;
};

}  // namespace poise
