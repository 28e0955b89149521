// ZmpModelFeedforward — the feedforward ZMP compensator of MAHRU-R §IV-B (eqs. 14–21):
// a flexible robot's ZMP does not follow its CoM reference as the LIPM says, but as the
// average model identified from a CoM excitation (`poise sim zmp-model`),
//     ZMP = a x_cr − b ẍ_cr   (per axis, about the support point; the LIPM: a = 1, b = h/g).
// Between two ZMP switches of the plan the ZMP p is constant, and the reference that puts
// this model's ZMP on p is the effective pendulum of λ = √(a/b) through the same end points
// as the plan's segment (x_s at the switch, x_e at the next one, T apart):
//     x_cr(t) − p = [(x_s − p) sinh(λ(T − t)) + (x_e − p) sinh(λ t)] / sinh(λ T),
// for which a (x_cr − p) − b ẍ_cr = (a − b λ²)(x_cr − p) = 0. The compensation is the
// difference to the plan's LIPM reference, zero at both ends (the position stays
// continuous; the velocity steps at a switch by the difference of the two pendulums).
// Axes: the feet's heading (sagittal) and across it (lateral); b = 0 switches an axis off.
//
// Stateless math; RT-safe.
#pragma once

#include "poise/common/types.hpp"

namespace poise {

struct ZmpModel {
  double a_sagittal{1.0}, a_lateral{1.0};  ///< [-], > 0
  double b_sagittal{0.0}, b_lateral{0.0};  ///< [s²], ≥ 0 (0: no compensation on that axis)
  bool enabled() const { return b_sagittal > 0.0 || b_lateral > 0.0; }
};

/// The effective pendulum's state on one axis at t ∈ [0, T] of a segment from x_s to x_e
/// about p, λ = √(a/b) [1/s]: position [m], velocity [m/s], acceleration [m/s²]. False
/// (outputs untouched) if T or λ is not a positive finite number.
bool effectivePendulum(double lambda, double p, double x_s, double x_e, double t, double T, double& x, double& v,
                       double& acc);

/// The compensation (added to the plan's CoM reference) in world x, y at time t of a plan
/// segment of duration T with ZMP p, from c_start (the plan's CoM at the segment's start) to
/// c_end, where the plan's own reference is (c, v, acc); yaw: the feet's heading [rad].
/// Writes zero where an axis is off or the segment is degenerate. RT-safe.
void zmpModelCompensation(const ZmpModel& model, double yaw, const Vec2& p, const Vec2& c_start, const Vec2& c_end,
                          double t, double T, const Vec2& c, const Vec2& v, const Vec2& acc, Vec2& dp, Vec2& dv,
                          Vec2& da);

}  // namespace poise
