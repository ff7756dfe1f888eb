#pragma once
// One geometric segment of a motion, parameterised by s in [0, 1], with its time scaling.
#include "devices/arm/profile.hpp"
#include "devices/arm/types.hpp"

#include <cstdint>

namespace labseq::arm {

enum class SegmentKind : uint8_t { Joint, Line, Arc };

struct Segment {
  SegmentKind kind = SegmentKind::Joint;
  Joints q0 = Joints::Zero(), q1 = Joints::Zero();  // joint endpoints (Cartesian: as validated)
  Eigen::Isometry3d x0 = Eigen::Isometry3d::Identity(), x1 = Eigen::Isometry3d::Identity();
  Eigen::Vector3d rotvec = Eigen::Vector3d::Zero();  // R1 * R0^T as axis*angle (base frame)
  // Arc: p(s) = centre + radius (cos(angle s) u + sin(angle s) v).
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), u = Eigen::Vector3d::Zero(),
                  v = Eigen::Vector3d::Zero();
  double radius = 0, angle = 0;
  Trapezoid profile;

  static Segment joint(const Joints& a, const Joints& b);
  static Segment line(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);
  // Arc from a through the position of via to b; false if the three points are (nearly) collinear.
  static bool arc(const Eigen::Isometry3d& a, const Eigen::Isometry3d& via,
                  const Eigen::Isometry3d& b, Segment& out);

  bool cartesian() const { return kind != SegmentKind::Joint; }
  double length() const;        // m (Cartesian) or largest joint travel (rad)
  double turn() const { return rotvec.norm(); }  // rad of orientation change
  Joints jointsAt(double s) const { return q0 + s * (q1 - q0); }
  // Pose at s and its derivative d(pose)/ds as a twist (base frame).
  void poseAt(double s, Eigen::Isometry3d& x, Vector6& dxDs) const;
};

}  // namespace labseq::arm
