#include "devices/arm/kinematics.hpp"

#include <cmath>

namespace labseq::arm {

namespace {
// Multiplies the running transform (r, p) by one DH row at angle theta.
inline void applyDh(const DhRow& row, double theta, Eigen::Matrix3d& r, Eigen::Vector3d& p) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(row.alpha), sa = std::sin(row.alpha);
  Eigen::Matrix3d l;
  l << ct, -st * ca, st * sa,
       st, ct * ca, -ct * sa,
       0, sa, ca;
  p += r * Eigen::Vector3d(row.a * ct, row.a * st, row.d);
  r = r * l;
}
}  // namespace

Eigen::Isometry3d forward(const ArmModel& m, const Joints& q) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < kDof; ++i) applyDh(m.dh[i], q[i] + m.dh[i].offset, r, p);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r * m.tool.linear();
  t.translation() = p + r * m.tool.translation();
  return t;
}

void forwardJacobian(const ArmModel& m, const Joints& q, Eigen::Isometry3d& pose, Jacobian& j) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, kDof> z, o;  // joint axes and origins (frame i-1 for joint i)
  for (int i = 0; i < kDof; ++i) {
    z.col(i) = r.col(2);
    o.col(i) = p;
    applyDh(m.dh[i], q[i] + m.dh[i].offset, r, p);
  }
  const Eigen::Vector3d tcp = p + r * m.tool.translation();
  pose = Eigen::Isometry3d::Identity();
  pose.linear() = r * m.tool.linear();
  pose.translation() = tcp;
  for (int i = 0; i < kDof; ++i) {
    j.block<3, 1>(0, i) = z.col(i).cross(tcp - o.col(i));
    j.block<3, 1>(3, i) = z.col(i);
  }
}

double manipulability(const Jacobian& j) {
  const double d = (j * j.transpose()).determinant();
  return d > 0 ? std::sqrt(d) : 0.0;
}

LimitCheck jointLimitMargin(const ArmModel& m, const Joints& q) {
  LimitCheck c{1e300, 0};
  for (int i = 0; i < kDof; ++i) {
    const double d = std::min(q[i] - m.qMin[i], m.qMax[i] - q[i]);
    if (d < c.margin) c = {d, i};
  }
  return c;
}

}  // namespace labseq::arm
