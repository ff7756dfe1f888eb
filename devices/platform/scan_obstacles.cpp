#include "devices/platform/scan_obstacles.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::platform {

ScanObstacles::ScanObstacles(const Map& map, ScanObstacleConfig config) : cfg_(config) {
  Box box;
  for (const Obstacle& o : map.obstacles())
    for (const Vec2& v : o.polygon) box.add(v);
  for (const Reflector& r : map.reflectors()) box.add(r.position);
  if (box.lo.x() > box.hi.x()) box.add({0, 0});  // an empty map: one cell, nothing near
  const double margin = cfg_.mapTolerance + 2 * cfg_.cell;
  origin_ = box.lo - Vec2(margin, margin);
  nx_ = static_cast<int>(std::ceil((box.hi.x() - box.lo.x() + 2 * margin) / cfg_.cell));
  ny_ = static_cast<int>(std::ceil((box.hi.y() - box.lo.y() + 2 * margin) / cfg_.cell));
  near_.assign(static_cast<size_t>(nx_) * static_cast<size_t>(ny_), 0);

  const double tol = cfg_.mapTolerance;
  const Vec2 t(tol, tol);
  for (const Obstacle& o : map.obstacles()) {
    const Polygon& poly = o.polygon;
    const Box b = boundingBox(poly);
    mark(b.lo, b.hi, [&](const Vec2& q) { return pointInPolygon(q, poly); });
    for (size_t i = 0; i < poly.size(); ++i) {
      const Vec2 &a = poly[i], &c = poly[(i + 1) % poly.size()];
      mark(a.cwiseMin(c) - t, a.cwiseMax(c) + t, [&](const Vec2& q) { return pointSegmentDistance(q, a, c) <= tol; });
    }
  }
  // A reflector is part of the map: its whole body (up to 5 cm across) plus the tolerance.
  for (const Reflector& r : map.reflectors()) {
    const double reach = 0.05 + tol;
    mark(r.position - Vec2(reach, reach), r.position + Vec2(reach, reach),
         [&](const Vec2& q) { return (q - r.position).norm() <= reach; });
  }
}

// Sets the cells with centres in [lo, hi] for which near(centre) holds.
void ScanObstacles::mark(const Vec2& lo, const Vec2& hi, const auto& near) {
  const int x0 = std::max(0, static_cast<int>(std::floor((lo.x() - origin_.x()) / cfg_.cell)));
  const int y0 = std::max(0, static_cast<int>(std::floor((lo.y() - origin_.y()) / cfg_.cell)));
  const int x1 = std::min(nx_ - 1, static_cast<int>(std::ceil((hi.x() - origin_.x()) / cfg_.cell)));
  const int y1 = std::min(ny_ - 1, static_cast<int>(std::ceil((hi.y() - origin_.y()) / cfg_.cell)));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      uint8_t& cell = near_[static_cast<size_t>(y) * static_cast<size_t>(nx_) + static_cast<size_t>(x)];
      if (!cell && near(origin_ + cfg_.cell * Vec2(x + 0.5, y + 0.5))) cell = 1;
    }
}

bool ScanObstacles::explained(const Vec2& p) const {
  const double fx = (p.x() - origin_.x()) / cfg_.cell, fy = (p.y() - origin_.y()) / cfg_.cell;
  if (!(fx >= 0 && fy >= 0 && fx < nx_ && fy < ny_)) return false;  // outside the map: nothing explains it
  return near_[static_cast<size_t>(fy) * static_cast<size_t>(nx_) + static_cast<size_t>(fx)] != 0;
}

void ScanObstacles::update(int scanner, const LaserScan& scan, const ScannerMount& mount, const Pose2& pose) {
  if (scanner < 0 || scanner >= kScanners) return;
  auto& pts = points_[static_cast<size_t>(scanner)];
  int n = 0;
  const double c = std::cos(pose.phi), s = std::sin(pose.phi);
  const Vec2 origin(pose.x + c * mount.x - s * mount.y, pose.y + s * mount.x + c * mount.y);
  const int count = std::clamp(scan.count, 0, LaserScan::kMaxBeams);
  if (count != dirCount_ || scan.angleMin != dirMin_ || scan.angleIncrement != dirIncrement_) {  // a new scan geometry
    for (int i = 0; i < count; ++i) {
      const double a = scan.angleMin + i * static_cast<double>(scan.angleIncrement);
      dirs_[static_cast<size_t>(i)] = {std::cos(a), std::sin(a)};
    }
    dirCount_ = count;
    dirMin_ = scan.angleMin;
    dirIncrement_ = scan.angleIncrement;
  }
  const double reach2 = cfg_.reach * cfg_.reach, far = cfg_.reach + std::hypot(mount.x, mount.y);
  const double ch = std::cos(pose.phi + mount.theta), sh = std::sin(pose.phi + mount.theta);
  for (int i = 0; i < count; ++i) {
    const double r = scan.ranges[static_cast<size_t>(i)];
    if (!(r > 0) || r > far) continue;  // no return, or too far to matter
    const Vec2& d = dirs_[static_cast<size_t>(i)];
    const Vec2 p = origin + r * Vec2(ch * d.x() - sh * d.y(), sh * d.x() + ch * d.y());
    if ((p - pose.position()).squaredNorm() > reach2 || explained(p)) continue;
    pts[static_cast<size_t>(n++)] = p;
  }
  count_[static_cast<size_t>(scanner)] = n;
}

bool ScanObstacles::in(const Corridor& k, const Pose2& pose) const {
  const double c = std::cos(pose.phi), s = std::sin(pose.phi);
  int inside = 0;
  for (int scanner = 0; scanner < kScanners; ++scanner)
    for (int i = 0; i < count_[static_cast<size_t>(scanner)]; ++i) {
      const Vec2 d = points_[static_cast<size_t>(scanner)][static_cast<size_t>(i)] - pose.position();
      const double x = c * d.x() + s * d.y(), y = -s * d.x() + c * d.y();
      if (x >= k.xMin && x <= k.xMax && std::abs(y) <= k.halfWidth && ++inside >= cfg_.minPoints) return true;
    }
  return false;
}

}  // namespace labseq::platform
