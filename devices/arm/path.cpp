#include "devices/arm/path.hpp"

#include "devices/arm/transform.hpp"

#include <cmath>
#include <numbers>

namespace labseq::arm {

Segment Segment::joint(const Joints& a, const Joints& b) {
  Segment s;
  s.kind = SegmentKind::Joint;
  s.q0 = a;
  s.q1 = b;
  return s;
}

Segment Segment::line(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  Segment s;
  s.kind = SegmentKind::Line;
  s.x0 = a;
  s.x1 = b;
  s.rotvec = rotationVector(b.linear() * a.linear().transpose());
  return s;
}

bool Segment::arc(const Eigen::Isometry3d& a, const Eigen::Isometry3d& via,
                  const Eigen::Isometry3d& b, Segment& out) {
  const Eigen::Vector3d p0 = a.translation();
  const Eigen::Vector3d ea = via.translation() - p0, eb = b.translation() - p0;
  const Eigen::Vector3d n = ea.cross(eb);
  if (n.norm() < 1e-6 * ea.norm() * eb.norm() || n.norm() < 1e-9) return false;
  // Circumcentre of the triangle (p0, via, b).
  const Eigen::Vector3d c =
      p0 + (eb.squaredNorm() * n.cross(ea) + ea.squaredNorm() * eb.cross(n)) / (2 * n.squaredNorm());
  out = line(a, b);
  out.kind = SegmentKind::Arc;
  out.centre = c;
  out.radius = (p0 - c).norm();
  out.u = (p0 - c) / out.radius;
  out.v = n.normalized().cross(out.u);
  const auto ang = [&](const Eigen::Vector3d& p) {
    const double t = std::atan2(out.v.dot(p - c), out.u.dot(p - c));
    return t < 0 ? t + 2 * std::numbers::pi : t;
  };
  double tv = ang(via.translation()), tb = ang(b.translation());
  if (tv > tb) {  // the other way round passes through via first
    out.v = -out.v;
    tv = 2 * std::numbers::pi - tv;
    tb = 2 * std::numbers::pi - tb;
  }
  out.angle = tb;
  return true;
}

double Segment::length() const {
  switch (kind) {
    case SegmentKind::Joint: return (q1 - q0).cwiseAbs().maxCoeff();
    case SegmentKind::Line: return (x1.translation() - x0.translation()).norm();
    case SegmentKind::Arc: return radius * angle;
  }
  return 0;
}

void Segment::poseAt(double s, Eigen::Isometry3d& x, Vector6& dxDs) const {
  const double th = rotvec.norm();
  x = Eigen::Isometry3d::Identity();
  if (th > 1e-12) {
    x.linear() = Eigen::AngleAxisd(s * th, rotvec / th).toRotationMatrix() * x0.linear();
  } else {
    x.linear() = x0.linear();
  }
  dxDs.tail<3>() = rotvec;
  if (kind == SegmentKind::Arc) {
    const double c = std::cos(angle * s), sn = std::sin(angle * s);
    x.translation() = centre + radius * (c * u + sn * v);
    dxDs.head<3>() = radius * angle * (-sn * u + c * v);
  } else {
    x.translation() = x0.translation() + s * (x1.translation() - x0.translation());
    dxDs.head<3>() = x1.translation() - x0.translation();
  }
}

}  // namespace labseq::arm
