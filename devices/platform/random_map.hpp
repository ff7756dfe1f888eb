// Random obstacle fields for planner tests and benchmarks.
#pragma once

#include "devices/platform/geometry.hpp"

#include <random>
#include <vector>

namespace labseq::platform {

// n convex polygons (4..7 vertices, circumradius in [rmin, rmax]) with centres uniform in
// [0, size]^2; they may overlap.
std::vector<Polygon> randomConvexPolygons(std::mt19937& rng, int n, double size, double rmin, double rmax);

}  // namespace labseq::platform
