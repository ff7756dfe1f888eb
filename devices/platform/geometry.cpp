#include "devices/platform/geometry.hpp"

#include <algorithm>

namespace labseq::platform {

double signedArea(const Polygon& p) {
  double a = 0;
  for (size_t i = 0, n = p.size(); i < n; ++i) a += cross(p[i], p[(i + 1) % n]);
  return 0.5 * a;
}

bool isConvex(const Polygon& p) {
  const size_t n = p.size();
  if (n < 3) return false;
  for (size_t i = 0; i < n; ++i) {
    const Vec2& a = p[i];
    const Vec2& b = p[(i + 1) % n];
    const Vec2& c = p[(i + 2) % n];
    if (cross(b - a, c - b) < -1e-12) return false;
  }
  return true;
}

static int orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double v = cross(b - a, c - a);
  const double eps = 1e-12 * ((b - a).squaredNorm() + (c - a).squaredNorm());
  return v > eps ? 1 : (v < -eps ? -1 : 0);
}

static bool onSegment(const Vec2& a, const Vec2& b, const Vec2& q) {
  return std::min(a.x(), b.x()) <= q.x() && q.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= q.y() && q.y() <= std::max(a.y(), b.y());
}

bool segmentsIntersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && onSegment(a, b, c)) return true;
  if (o2 == 0 && onSegment(a, b, d)) return true;
  if (o3 == 0 && onSegment(c, d, a)) return true;
  if (o4 == 0 && onSegment(c, d, b)) return true;
  return false;
}

bool isSimple(const Polygon& p) {
  const size_t n = p.size();
  if (n < 3 || std::abs(signedArea(p)) < 1e-12) return false;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      if ((p[i] - p[j]).squaredNorm() < 1e-18) return false;
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      if (adjacent) continue;
      if (segmentsIntersect(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n])) return false;
    }
  return true;
}

Polygon ccw(Polygon p) {
  if (signedArea(p) < 0) std::reverse(p.begin(), p.end());
  return p;
}

bool pointInPolygon(const Vec2& q, const Polygon& p) {
  bool in = false;
  for (size_t i = 0, n = p.size(), j = n - 1; i < n; j = i++) {
    const Vec2& a = p[i];
    const Vec2& b = p[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) &&
        q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

std::vector<Polygon> triangulate(const Polygon& poly) {
  std::vector<Polygon> out;
  std::vector<Vec2> v = poly;
  while (v.size() > 3) {
    const size_t n = v.size();
    bool clipped = false;
    for (size_t i = 0; i < n && !clipped; ++i) {
      const Vec2& a = v[(i + n - 1) % n];
      const Vec2& b = v[i];
      const Vec2& c = v[(i + 1) % n];
      if (cross(b - a, c - b) <= 0) continue;  // reflex or degenerate: not an ear
      bool empty = true;
      for (size_t k = 0; k < n && empty; ++k) {
        if (k == i || k == (i + 1) % n || k == (i + n - 1) % n) continue;
        const Vec2& q = v[k];
        empty = !(cross(b - a, q - a) >= 0 && cross(c - b, q - b) >= 0 && cross(a - c, q - c) >= 0);
      }
      if (!empty) continue;
      out.push_back({a, b, c});
      v.erase(v.begin() + static_cast<long>(i));
      clipped = true;
    }
    if (!clipped) break;  // numerically degenerate input; the rest is emitted as one piece
  }
  out.push_back(v);
  return out;
}

Box boundingBox(const Polygon& p) {
  Box b;
  for (const Vec2& v : p) b.add(v);
  return b;
}

double pointSegmentDistance(const Vec2& q, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - q).norm();
}

}  // namespace labseq::platform
