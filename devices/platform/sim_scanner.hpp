// A simulated LMS1xx-class laser scanner: each beam of a scan is ray-cast against the scene's
// walls, reflectors and obstacles; ranges and intensities (RSSI) carry noise. Reflectors read
// bright, walls and obstacles dim; a beam partly on a reflector reads a mix (beams are as wide as
// the angular increment). Allocation-free per scan.
//
// The noise-free part of a scan (which surface each beam meets, where, how bright) is kept while
// neither the scanner's pose nor the scene changed (ScanScene::revision): a standing platform
// ray-casts once and every scan after it draws fresh noise on the kept geometry, as a real
// scanner's every scan is new noise on the same room.
#pragma once

#include "devices/platform/ekf.hpp"
#include "devices/platform/laser_scan.hpp"
#include "devices/platform/normal_noise.hpp"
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
  // How the noise-free scan is found. Both give the same scan to the bit (test_sim_scanner.cpp);
  // the reference is for tests and the benchmark.
  enum class Cast : uint8_t {
    Indexed,     // each segment and disc is turned into the beams its angular interval covers
    BruteForce,  // every beam against every segment and disc (the reference)
  };
  Cast cast = Cast::Indexed;
  bool reuseCast = true;  // keep the noise-free scan while neither the scanner's pose nor the scene moved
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
  // Ray-casts done so far (scans taken while nothing moved reuse the last one).
  uint64_t casts() const { return casts_; }

 private:
  template <bool kAllBeams, class Hit>
  void forBeams(double lo, double span, Hit&& hit);
  template <bool kAllBeams>
  void cast(const Pose2& platform);

  const ScanScene& scene_;
  ScannerMount mount_;
  SimScannerConfig cfg_;
  std::array<double, LaserScan::kMaxBeams> cos_{}, sin_{};  // beam directions, scanner frame
  std::array<double, LaserScan::kMaxBeams> hit_{};
  std::array<Surface, LaserScan::kMaxBeams> surface_{};
  std::array<double, LaserScan::kMaxBeams> cover_{}, reflectorRange_{};  // share of the beam on a reflector, its range
  // The noise-free scan: per beam whether it has an echo, its range and intensity; valid for castPose_
  // at castRevision_ of the scene.
  std::array<bool, LaserScan::kMaxBeams> echo_{};
  std::array<double, LaserScan::kMaxBeams> cleanRange_{};
  std::array<float, LaserScan::kMaxBeams> cleanIntensity_{};
  bool castValid_ = false;
  Pose2 castPose_;
  uint64_t castRevision_ = 0, casts_ = 0;
  LaserScan scan_;
  bool fresh_ = false;
  ScannerHealth health_ = ScannerHealth::Ok;
  NormalNoise noise_;  // per beam: range, then intensity
};

}  // namespace labseq::platform
