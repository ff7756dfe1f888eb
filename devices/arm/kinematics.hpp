#pragma once
// Forward kinematics, geometric Jacobian and manipulability of a serial DH chain (analytic,
// fixed-size, no allocation).
#include "devices/arm/pa10_model.hpp"

namespace labseq::arm {

// Base -> TCP pose (the tool transform of the model included).
Eigen::Isometry3d forward(const ArmModel& m, const Joints& q);

// Pose and geometric Jacobian at the TCP, in the base frame: rows vx vy vz wx wy wz.
void forwardJacobian(const ArmModel& m, const Joints& q, Eigen::Isometry3d& pose, Jacobian& j);

// Yoshikawa's measure sqrt(det(J J^T)); 0 at a singularity.
double manipulability(const Jacobian& j);

// Largest excursion beyond [q_min, q_max] (rad, >= 0) and the joint (index) where it happens.
struct LimitCheck {
  double margin;  // distance to the nearest limit (rad); negative if outside
  int joint;      // index of that joint
};
LimitCheck jointLimitMargin(const ArmModel& m, const Joints& q);

}  // namespace labseq::arm
