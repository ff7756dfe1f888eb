#pragma once
// Poses in the bench plane, shared by the robot and the simulated lab: a platform pose (x, y,
// heading) as a 3-D transform, a transform's heading, an angle wrapped to (-pi, pi].
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "devices/platform/geometry.hpp"

namespace labseq::robot {

inline Eigen::Isometry3d planar(double x, double y, double phi) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, 0);
  t.linear() = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}
inline Eigen::Isometry3d pose3(const platform::Pose2& p) { return planar(p.x, p.y, p.phi); }
inline double yaw(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }
inline double wrap(double a) { return std::remainder(a, 2 * std::numbers::pi); }

}  // namespace labseq::robot
