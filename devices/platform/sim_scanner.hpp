// A simulated LMS1xx-class laser scanner: each beam of a scan is ray-cast against the scene's
// walls, reflectors and obstacles; ranges and intensities (RSSI) carry noise. Reflectors read
// bright, walls and obstacles dim; a beam partly on a reflector reads a mix (beams are as wide as
// the angular increment). Allocation-free per scan.
#pragma once

#include "devices/platform/ekf.hpp"
#include "devices/platform/laser_scan.hpp"
#include "devices/platform/scan_scene.hpp"

#include <array>
#include <cstdint>

namespace labseq::platform {

struct SimScannerConfig {
  int beams = 541;                          // LMS1xx: 270 deg at 0.5 deg
  double angleMin = -135.0 * M_PI / 180.0;  // rad, beam 0 (counter-clockwise, 0 = ahead)
  double angleIncrement = 0.5 * M_PI / 180.0;
  double rangeMax = 15.0;    // m; a beam that hits nothing within it reads 0
  double rangeSigma = 0.004;  // m, per beam
  // RSSI on an 8-bit scale: retro-reflective foil saturates, paint and clothing do not.
  float wallIntensity = 90, obstacleIntensity = 60, reflectorIntensity = 235, intensitySigma = 8;
};

class SimScanner : public LaserScanner {
 public:
  // Throws std::invalid_argument for a beam count outside 1..LaserScan::kMaxBeams or a
  // non-positive increment or range.
  SimScanner(const ScanScene& scene, const ScannerMount& mount, const SimScannerConfig& config, uint32_t seed);

  // Takes one scan from the platform's true pose; it becomes the scan takeScan() hands out.
  void capture(const Pose2& platform, double stamp);
  // Fault injection: anything but Ok makes the scanner report it (and stop producing scans).
  void setHealth(ScannerHealth h) { health_ = h; }

  bool takeScan(LaserScan& out) override;
  ScannerHealth health() const override { return health_; }

  const LaserScan& latest() const { return scan_; }
  const ScannerMount& mount() const { return mount_; }

 private:
  template <class Hit>
  void forBeams(double lo, double span, Hit&& hit);
  void normalPair(double& a, double& b);

  const ScanScene& scene_;
  ScannerMount mount_;
  SimScannerConfig cfg_;
  std::array<double, LaserScan::kMaxBeams> cos_{}, sin_{};  // beam directions, scanner frame
  std::array<double, LaserScan::kMaxBeams> hit_{};
  std::array<Surface, LaserScan::kMaxBeams> surface_{};
  std::array<double, LaserScan::kMaxBeams> cover_{}, reflectorRange_{};  // share of the beam on a reflector, its range
  LaserScan scan_;
  bool fresh_ = false;
  ScannerHealth health_ = ScannerHealth::Ok;
  uint64_t rng_;  // xorshift64* state, never 0
};

}  // namespace labseq::platform
