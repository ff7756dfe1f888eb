#pragma once
// Basic value types of the arm engine. All SI: metres, radians, seconds, newtons, newton-metres.
#include <Eigen/Geometry>

namespace labseq::arm {

inline constexpr int kDof = 7;
using Joints = Eigen::Matrix<double, kDof, 1>;
using Jacobian = Eigen::Matrix<double, 6, kDof>;
// Twist (vx vy vz wx wy wz) or wrench (fx fy fz tx ty tz).
using Vector6 = Eigen::Matrix<double, 6, 1>;

}  // namespace labseq::arm
