#include "devices/platform/reflector_extraction.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::platform {
namespace {

float range(const LaserScan& s, int i) { return s.ranges[static_cast<size_t>(i)]; }

bool bright(const LaserScan& s, int i, const ReflectorShape& shape) {
  return range(s, i) > 0 && s.intensities[static_cast<size_t>(i)] >= shape.minIntensity;
}

// The share of beam i that lay on the reflector, from its intensity.
double share(const LaserScan& s, int i, const ReflectorShape& shape) {
  if (!(range(s, i) > 0)) return 0;
  const double f = (s.intensities[static_cast<size_t>(i)] - shape.backgroundIntensity) /
                   static_cast<double>(shape.reflectorIntensity - shape.backgroundIntensity);
  return std::clamp(f, 0.0, 1.0);
}

double angle(const LaserScan& s, int i) { return s.angleMin + i * static_cast<double>(s.angleIncrement); }

}  // namespace

int extractReflectors(const LaserScan& scan, uint8_t scanner, const ReflectorShape& shape, Detection* out, int max) {
  int n = 0;
  const int count = std::clamp(scan.count, 0, LaserScan::kMaxBeams);
  const double r = shape.centreOffset;
  int i = 0;
  while (i < count && n < max) {
    if (!bright(scan, i, shape)) {
      ++i;
      continue;
    }
    // One run: neighbouring bright beams without a jump in range.
    const int first = i;
    while (i + 1 < count && bright(scan, i + 1, shape) && std::abs(range(scan, i + 1) - range(scan, i)) <= shape.maxRangeJump) ++i;
    const int last = i++;

    // The run and its partly covered neighbours, weighed by their share: centre and width.
    const int lo = std::max(0, first - 1), hi = std::min(count - 1, last + 1);
    double weight = 0, sumAngle = 0;
    for (int k = lo; k <= hi; ++k) {
      const double w = share(scan, k, shape);
      weight += w;
      sumAngle += w * angle(scan, k);
    }
    if (!(weight > 0)) continue;  // a threshold at or below the background: no share to weigh by
    const double bearing = sumAngle / weight;
    double nearest = range(scan, first);
    for (int k = first; k <= last; ++k) nearest = std::min(nearest, static_cast<double>(range(scan, k)));
    const double spacing = nearest * scan.angleIncrement;
    if (std::abs(weight * spacing - shape.diameter) > 0.5 * spacing + shape.widthTolerance) continue;  // a shiny wall, or a fragment

    // Each bright beam's hit point lies on the circle of radius r around the centre: that gives
    // the centre's range along the bearing; the weighted mean over the run (not the nearest beam:
    // the minimum of noisy ranges reads short).
    double sumRange = 0, sumWeight = 0;
    for (int k = first; k <= last; ++k) {
      const double rho = range(scan, k), delta = angle(scan, k) - bearing, across = rho * std::sin(delta);
      const double w = share(scan, k, shape);
      sumRange += w * (rho * std::cos(delta) + std::sqrt(std::max(0.0, r * r - across * across)));
      sumWeight += w;
    }
    if (sumWeight > 0) out[n++] = {sumRange / sumWeight, bearing, scanner};
  }
  return n;
}

}  // namespace labseq::platform
