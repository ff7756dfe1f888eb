// Conservative expansion of obstacles by the robot radius (configuration-space obstacles).
#pragma once

#include "devices/platform/geometry.hpp"

#include <vector>

namespace labseq::platform {

// Expands a convex counter-clockwise polygon by r: edges are offset outward by r and each corner
// arc is replaced by its circumscribed polygonal chain (steps of at most max_step radians), so the
// result contains the Minkowski sum of the polygon with the disc of radius r.
Polygon expandConvex(const Polygon& convex, double r, double maxStep);

// Any simple polygon: convex ones expand directly, others are triangulated first. The union of the
// returned convex pieces contains the Minkowski sum (the sum distributes over the union).
std::vector<Polygon> expandObstacle(const Polygon& simpleCcw, double r, double maxStep);

}  // namespace labseq::platform
