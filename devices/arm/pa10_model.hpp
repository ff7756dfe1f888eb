#pragma once
// The kinematic and dynamic-limit model of the arm. One struct of data, filled in one place
// (pa10_model.cpp) for the Mitsubishi PA-10 (PA10-7C).
#include "devices/arm/types.hpp"

#include <array>

namespace labseq::arm {

// Standard (distal) Denavit-Hartenberg row: T_i = Rz(theta + offset) Tz(d) Tx(a) Rx(alpha).
struct DhRow {
  double a, alpha, d, offset;
};

struct ArmModel {
  std::array<DhRow, kDof> dh;
  Joints qMin, qMax;   // rad
  Joints qdMax;         // rad/s
  Joints qddMax;        // rad/s^2
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();  // flange -> tool centre point (TCP)
  Joints park;           // folded transport configuration (arm start / stop)
  double maxLinSpeed;  // m/s, Cartesian TCP speed at speed scale 1
  double maxAngSpeed;  // rad/s
  double maxLinAccel;  // m/s^2
  double maxAngAccel;  // rad/s^2
  double minManipulability;  // sqrt(det(J J^T)) below which a pose counts as singular
};

// The PA-10 with the lab tool (FTS + parallel gripper) mounted.
ArmModel pa10Model();

}  // namespace labseq::arm
