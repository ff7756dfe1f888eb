#include "devices/arm/transform.hpp"

#include <cmath>

namespace labseq::arm {

Eigen::Isometry3d fromCoordspec(const Coordspec& c) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(c[0], c[1], c[2]);
  t.linear() = (Eigen::AngleAxisd(c[5], Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(c[4], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(c[3], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

Coordspec toCoordspec(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.linear();
  // R = Rz*Ry*Rx: r(2,0) = -sin(ry), r(2,1) = cos(ry) sin(rx), r(2,2) = cos(ry) cos(rx).
  const double ry = std::atan2(-r(2, 0), std::hypot(r(0, 0), r(1, 0)));
  double rx = 0.0;
  double rz = 0.0;
  if (std::abs(std::cos(ry)) > 1e-9) {
    rx = std::atan2(r(2, 1), r(2, 2));
    rz = std::atan2(r(1, 0), r(0, 0));
  } else {  // gimbal lock: only rz -/+ rx is defined; put it all in rz.
    rz = std::atan2(-r(0, 1), r(1, 1));
  }
  const Eigen::Vector3d p = t.translation();
  return {p.x(), p.y(), p.z(), rx, ry, rz};
}

Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  const Eigen::Quaterniond qa(a.linear());
  const Eigen::Quaterniond qb(b.linear());
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = qa.slerp(s, qb).toRotationMatrix();
  t.translation() = a.translation() + s * (b.translation() - a.translation());
  return t;
}

Eigen::Vector3d rotationVector(const Eigen::Matrix3d& r) {
  // Via the quaternion: stable at small angles and at pi (unlike acos of the trace).
  Eigen::Quaterniond q(r);
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double sn = q.vec().norm();
  if (sn < 1e-12) return 2.0 * q.vec();
  const double angle = 2.0 * std::atan2(sn, q.w());
  return q.vec() * (angle / sn);
}

Vector6 poseError(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to) {
  Vector6 e;
  e.head<3>() = to.translation() - from.translation();
  e.tail<3>() = rotationVector(to.linear() * from.linear().transpose());
  return e;
}

double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return rotationVector(b * a.transpose()).norm();
}

}  // namespace labseq::arm
