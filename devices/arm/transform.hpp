#pragma once
// Coordspecs and pose arithmetic shared by the planner, the controller and the VM.
#include "devices/arm/types.hpp"

#include <array>

namespace labseq::arm {

// x y z rx ry rz: translation, then rotations about the FIXED axes X, then Y, then Z,
// i.e. R = Rz(rz) * Ry(ry) * Rx(rx) (docs/CONVENTIONS.md).
using Coordspec = std::array<double, 6>;

Eigen::Isometry3d fromCoordspec(const Coordspec& c);
// Inverse of from_coordspec; ry is returned in [-pi/2, pi/2] (at |ry| = pi/2, rx is set to 0).
Coordspec toCoordspec(const Eigen::Isometry3d& t);

// Pose interpolation: linear in translation, slerp in rotation, s in [0, 1].
Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s);

// Error taking `from` to `to`, expressed in the base frame: (dp, rotation vector of R_to * R_from^T).
Vector6 poseError(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to);

// Rotation angle (rad) between two orientations, in [0, pi].
double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// Rotation vector (axis * angle) of a rotation matrix; robust near 0 and pi.
Eigen::Vector3d rotationVector(const Eigen::Matrix3d& r);

}  // namespace labseq::arm
