// One laser scanner as the robot sees it: raw scans (ranges and reflectivity), nothing extracted.
// Implementations: the simulated scanner (ray-cast against the world) and the SICK LMS1xx/5xx-class
// driver (CoLa A over TCP). Reflectors and obstacles are found from these scans by the robot.
#pragma once

#include <array>
#include <cstdint>

namespace labseq::platform {

// A scan in the scanner's own frame: beam i points at angleMin + i * angleIncrement (rad,
// counter-clockwise, 0 = straight ahead). Fixed capacity so that copying one allocates nothing.
struct LaserScan {
  static constexpr int kMaxBeams = 1141;  // LMS5xx: 190 deg at 1/6 deg; LMS1xx: 270 deg at 0.5 deg = 541
  double stamp = 0;                       // s, the robot's clock, at the first beam
  float angleMin = 0, angleIncrement = 0;
  float rangeMax = 0;                     // m; a beam that saw nothing reads 0
  uint32_t sequence = 0;                  // the scanner's scan counter (gaps: lost scans)
  int count = 0;                          // beams used
  std::array<float, kMaxBeams> ranges{};       // m
  std::array<float, kMaxBeams> intensities{};  // reflectivity (RSSI), the device's own scale
};

enum class ScannerHealth : uint8_t { Ok, Silent, BadFrame, Disconnected, OutOfRange };

class LaserScanner {
 public:
  virtual ~LaserScanner() = default;
  // Copies the newest scan completed since the last call into `out`; false when there is none.
  // Never blocks, never allocates (called from the control step).
  virtual bool takeScan(LaserScan& out) = 0;
  // Not Ok: the scanner cannot be trusted now; the platform stops and says why.
  virtual ScannerHealth health() const = 0;
  // Why health() is not Ok, in the device's words (a driver's last error), written NUL-terminated
  // into `out`; empty when it cannot say more than health(). Called on the failure path only (a
  // driver may take its lock here).
  virtual void healthDetail(char* out, std::size_t size) const {
    if (size) out[0] = 0;
  }
};

}  // namespace labseq::platform
