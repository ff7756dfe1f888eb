#include "devices/platform/expand.hpp"

#include <cmath>

namespace labseq::platform {

Polygon expandConvex(const Polygon& p, double r, double maxStep) {
  const size_t n = p.size();
  if (r <= 0) return p;
  Polygon out;
  for (size_t i = 0; i < n; ++i) {
    const Vec2& prev = p[(i + n - 1) % n];
    const Vec2& v = p[i];
    const Vec2& next = p[(i + 1) % n];
    const Vec2 din = (v - prev).normalized(), dout = (next - v).normalized();
    // Outward normal of a ccw edge with direction d is (d.y, -d.x).
    const double a0 = std::atan2(-din.x(), din.y());
    double turn = std::atan2(cross(din, dout), din.dot(dout));  // exterior angle, > 0 for convex
    if (turn < 0) turn = 0;
    const int k = std::max(1, static_cast<int>(std::ceil(turn / maxStep - 1e-9)));
    const double step = turn / k;
    // Consecutive tangent lines of the arc at a0 + j*step meet at a0 + (j+0.5)*step, r/cos(step/2) out.
    const double reach = r / std::cos(0.5 * step);
    for (int j = 0; j < k; ++j) {
      const double a = a0 + (j + 0.5) * step;
      out.push_back(v + reach * Vec2(std::cos(a), std::sin(a)));
    }
  }
  return out;
}

std::vector<Polygon> expandObstacle(const Polygon& poly, double r, double maxStep) {
  std::vector<Polygon> out;
  if (isConvex(poly)) {
    out.push_back(expandConvex(poly, r, maxStep));
    return out;
  }
  for (const Polygon& tri : triangulate(poly)) out.push_back(expandConvex(tri, r, maxStep));
  return out;
}

}  // namespace labseq::platform
