// The area ahead of the platform that must be free of obstacles while it drives.
#pragma once

namespace labseq::platform {

// Rectangle in the platform frame: x_min <= x <= x_max, |y| <= half_width.
struct Corridor {
  double xMin = 0, xMax = 0, halfWidth = 0;
};

}  // namespace labseq::platform
