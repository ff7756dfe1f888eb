// Obstacles from laser scans, as the robot finds them: scan points near the platform that the
// static map does not explain (farther than a tolerance from every wall, bench and reflector)
// are kept per scanner until its next scan; the corridor test counts those inside the corridor.
// The map test is one lookup in a grid precomputed from the map. Allocation-free after construction.
#pragma once

#include "devices/platform/ekf.hpp"
#include "devices/platform/laser_scan.hpp"
#include "devices/platform/corridor.hpp"
#include "devices/platform/map.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace labseq::platform {

struct ScanObstacleConfig {
  double mapTolerance = 0.05;  // m: a point this close to the static map is the map (the pose estimate is within mm)
  double cell = 0.02;          // m, resolution of the map's lookup grid
  double reach = 1.5;          // m from the platform centre: farther points cannot be in any corridor
  int minPoints = 2;           // unexplained points in the corridor that make an obstacle (one may be noise)
};

class ScanObstacles {
 public:
  static constexpr int kScanners = 2;

  explicit ScanObstacles(const Map& map, ScanObstacleConfig config = {});

  // Replaces scanner k's points with those of `scan` that the map does not explain; `pose` is the
  // platform's estimated pose when the scan was taken, `mount` the scanner's place on it.
  void update(int scanner, const LaserScan& scan, const ScannerMount& mount, const Pose2& pose);
  // True when at least minPoints of the kept points lie inside the corridor of the platform at pose.
  bool in(const Corridor& corridor, const Pose2& pose) const;
  // True when a floor point (world frame) lies within the tolerance of the static map.
  bool explained(const Vec2& p) const;
  int unexplained() const { return count_[0] + count_[1]; }

 private:
  void mark(const Vec2& lo, const Vec2& hi, const auto& near);

  ScanObstacleConfig cfg_;
  Vec2 origin_;
  int nx_ = 0, ny_ = 0;
  std::vector<uint8_t> near_;  // per cell: its centre lies within the tolerance of the map
  std::array<std::array<Vec2, LaserScan::kMaxBeams>, kScanners> points_{};
  std::array<int, kScanners> count_{};
  std::array<Vec2, LaserScan::kMaxBeams> dirs_{};  // beam directions of the last scan geometry, scanner frame
  int dirCount_ = -1;
  float dirMin_ = 0, dirIncrement_ = 0;
};

}  // namespace labseq::platform
