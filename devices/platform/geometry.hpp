// 2-D geometry primitives shared by map, planner, simulation and SVG output.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <vector>

namespace labseq::platform {

using Vec2 = Eigen::Vector2d;

struct Pose2 {
  double x = 0, y = 0, phi = 0;
  Vec2 position() const { return {x, y}; }
};

struct Box {
  Vec2 lo{1e300, 1e300}, hi{-1e300, -1e300};
  void add(const Vec2& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  bool overlaps(const Box& o) const {
    return lo.x() <= o.hi.x() && o.lo.x() <= hi.x() && lo.y() <= o.hi.y() && o.lo.y() <= hi.y();
  }
};

// Vertices in order; closed implicitly (last connects to first).
using Polygon = std::vector<Vec2>;

inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
inline double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

double signedArea(const Polygon& p);
bool isConvex(const Polygon& p);  // counter-clockwise and convex (collinear vertices allowed)
// True when the polygon has >= 3 vertices, no repeated vertex and no two non-adjacent edges touch.
bool isSimple(const Polygon& p);
// Counter-clockwise copy.
Polygon ccw(Polygon p);
// Proper or touching intersection of closed segments ab and cd.
bool segmentsIntersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);
bool pointInPolygon(const Vec2& q, const Polygon& p);  // even-odd rule, boundary unspecified
// Splits a simple counter-clockwise polygon into triangles (ear clipping).
std::vector<Polygon> triangulate(const Polygon& p);
Box boundingBox(const Polygon& p);
// Distance from q to segment ab.
double pointSegmentDistance(const Vec2& q, const Vec2& a, const Vec2& b);

}  // namespace labseq::platform
