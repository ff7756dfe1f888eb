#pragma once
// The kinematic and dynamic-limit model of the arm. One struct of data, filled in one place
// (pa10_model.cpp) for the Mitsubishi PA-10 (PA10-7C).
#include "arm/types.hpp"

#include <array>

namespace labseq::arm {

// Standard (distal) Denavit-Hartenberg row: T_i = Rz(theta + offset) Tz(d) Tx(a) Rx(alpha).
struct DhRow {
  double a, alpha, d, offset;
};

struct ArmModel {
  std::array<DhRow, kDof> dh;
  Joints q_min, q_max;   // rad
  Joints qd_max;         // rad/s
  Joints qdd_max;        // rad/s^2
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();  // flange -> tool centre point (TCP)
  Joints park;           // folded transport configuration (arm start / stop)
  double max_lin_speed;  // m/s, Cartesian TCP speed at speed scale 1
  double max_ang_speed;  // rad/s
  double max_lin_accel;  // m/s^2
  double max_ang_accel;  // rad/s^2
  double min_manipulability;  // sqrt(det(J J^T)) below which a pose counts as singular
};

// The PA-10 with the lab tool (FTS + parallel gripper) mounted.
ArmModel pa10_model();

}  // namespace labseq::arm
