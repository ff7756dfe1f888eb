#pragma once
// Basic value types of the arm engine. All SI: metres, radians, seconds, newtons, newton-metres.
#include <Eigen/Geometry>
#include <string>

namespace labseq::arm {

inline constexpr int kDof = 7;
using Joints = Eigen::Matrix<double, kDof, 1>;
using Jacobian = Eigen::Matrix<double, 6, kDof>;
// Twist (vx vy vz wx wy wz) or wrench (fx fy fz tx ty tz).
using Vector6 = Eigen::Matrix<double, 6, 1>;

// Result of anything that can be refused (planning, start of an action). Not used on the
// realtime path: an empty message means success.
struct Status {
  std::string error;
  bool ok() const { return error.empty(); }
  static Status Ok() { return {}; }
  static Status Fail(std::string msg) { return {std::move(msg)}; }
};

// What a running action reports after each control period (BehaviorTree.CPP shape).
enum class ActionState { Idle, Running, Succeeded, Failed };

}  // namespace labseq::arm
