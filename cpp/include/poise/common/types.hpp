// poise — common types and conventions.
//
// Conventions (stated once, used everywhere):
//  * SI units: m, rad, s, kg, N, N·m. Angles in radians unless a name says _deg.
//  * Frames: `world` (z up, gravity −9.81 z), `base` (= pelvis), `shank`, `foot`.
//    A variable names its frame: p_com_world, R_world_base (maps base → world
//    coordinates), w_foot_world (a wrench expressed in world).
//  * Wrenches are [force(3); torque(3)]; spatial velocities [linear(3); angular(3)]
//    (Pinocchio's ordering).
//  * Ankle: q_ankle = [roll, pitch]; the foot's orientation in the shank frame is
//    R_shank_foot = Ry(pitch) · Rx(roll) (pitch axis on the shank, then roll).
//    Actuator (crank) angles θ = [crank_a, crank_b].
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products, rotations
#include <cstdint>

namespace poise {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
using RowMatX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Mat3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;

}  // namespace poise
