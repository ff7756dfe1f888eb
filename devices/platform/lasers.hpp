// The two 180-degree laser scanners (front, back) as the controller sees them.
#pragma once

#include "devices/platform/ekf.hpp"

namespace labseq::platform {

// Rectangle in the platform frame: x_min <= x <= x_max, |y| <= half_width.
struct Corridor {
  double xMin = 0, xMax = 0, halfWidth = 0;
};

class LaserScanners {
 public:
  virtual ~LaserScanners() = default;
  // Copies the reflector detections of a scan completed since the last call into out (at most
  // max); returns their count, or -1 when no new scan is available. Never blocks.
  virtual int takeScan(Detection* out, int max) = 0;
  // True when the latest scan has points (not part of the static map) inside the corridor.
  virtual bool obstacleIn(const Corridor& corridor) const = 0;
};

}  // namespace labseq::platform
