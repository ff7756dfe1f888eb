// Reflectors from one raw laser scan, as the robot finds them: runs of neighbouring bright beams
// (intensity at or above a threshold, ranges continuous) whose width matches the installed
// reflectors; each accepted run gives one Detection (range and bearing of the reflector's centre)
// for the EKF. A beam only partly on the reflector reads between the reflector's and the
// background's intensity: that share weighs the beam, which places the centre and measures the
// width to a fraction of a beam. Allocation-free.
#pragma once

#include "devices/platform/ekf.hpp"
#include "devices/platform/laser_scan.hpp"

namespace labseq::platform {

struct ReflectorShape {
  // The scanner's RSSI scale: a beam wholly on reflective foil, on paint or plaster, and the
  // threshold between them that starts a run.
  float reflectorIntensity = 235, backgroundIntensity = 90, minIntensity = 160;
  double diameter = 0.04;         // m, width of the reflector across the beam
  double centreOffset = 0.02;     // m from the surface to the surveyed point: a cylinder's radius (0 for a flat strip)
  double widthTolerance = 0.02;   // m, plus half a beam spacing, between the measured and the known width
  double maxRangeJump = 0.05;     // m between neighbouring beams of one run
};

// Appends the detections of `scan` (tagged with `scanner`) to out, at most max; returns how many.
int extractReflectors(const LaserScan& scan, uint8_t scanner, const ReflectorShape& shape, Detection* out, int max);

}  // namespace labseq::platform
