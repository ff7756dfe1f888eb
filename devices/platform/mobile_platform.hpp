// The mobile platform engine: EKF localization on CAN odometry, gyro and the reflectors it
// extracts from raw laser scans, path planning on the lab map, motion execution, CAN and scanner
// watchdogs, and obstacle stops from scan points the map does not explain.
// Actions follow docs/CONVENTIONS.md: start_*() validates and refuses with an error (nothing
// moves), step(dt) advances one control period without allocating, halt() stops.
#pragma once

#include "devices/common/action_status.hpp"
#include "devices/common/result.hpp"
#include "devices/platform/can_bus.hpp"
#include "devices/platform/ekf.hpp"
#include "devices/platform/gyro_sequence.hpp"
#include "devices/platform/laser_scan.hpp"
#include "devices/platform/map.hpp"
#include "devices/platform/motion.hpp"
#include "devices/platform/planner.hpp"
#include "devices/platform/reflector_extraction.hpp"
#include "devices/platform/scan_obstacles.hpp"

#include <array>
#include <cmath>
#include <functional>
#include <string_view>

namespace labseq::platform {

// Where the platform came to rest relative to its target, in the target's frame (x forward
// along the target heading, y to the left), from the settled pose estimate. The arm compensates it.
struct Deviation {
  double dx = 0, dy = 0, dphi = 0;
  Pose2 target, estimate;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of the estimate (x, y, phi)
};

struct ObstacleEvent {
  enum Kind { Blocked, Cleared } kind;
  double time;  // s since construction
  Pose2 pose;
};

struct PlatformConfig {
  EkfConfig ekf;
  MotionConfig motion;
  PlannerOptions planner;
  double sensorTimeout = 0.05;      // s: an odometry or fresh gyro frame older than this is a fault
  int gyroMaxIrregular = 5;         // lost or stale gyro frames within one second that make a fault
  double scanTimeout = 0.2;         // s without a scan from either scanner while moving is a fault
  ReflectorShape reflectors;        // what a reflector looks like in a scan
  ScanObstacleConfig obstacles;     // which scan points are obstacles
  double obstacleTimeout = 300.0;   // s waiting for an obstacle (a person passing) before the action fails
  double obstacleClearTime = 0.5;  // s the corridor must stay free before resuming
  double obstacleLookahead = 0.30;  // m checked beyond the footprint and the braking distance
  double settleTime = 0.30;         // s standing still before the deviation is taken
  double maxForward = 5.0;          // m, largest |distance| for forward()
};

class MobilePlatform {
 public:
  // The scanners' mounts are config.ekf.scanners[0] (front) and [1] (back).
  MobilePlatform(const Map& map, CanBus& bus, LaserScanner& front, LaserScanner& back, PlatformConfig config = {});

  // Initial localization (e.g. at the charger) with 1-sigma uncertainties.
  void setPose(const Pose2& pose, double sigmaXy = 0.01, double sigmaPhi = 0.01);

  Result<> startMove(std::string_view station);  // `mobile move <device>`
  Result<> startMoveTo(const Pose2& goal);
  Result<> startForward(double distance);         // `mobile forward <distance>`, negative = back
  ActionStatus step(double dt);
  void halt();

  const Deviation& deviation() const { return deviation_; }  // valid after Succeeded
  const char* failure() const { return failure_.data(); }    // reason after Failed
  Pose2 pose() const { return ekf_.pose(); }                  // estimate at the last step
  Pose2 poseNow(double secondsSinceStep) const { return ekf_.poseAhead(secondsSinceStep); }
  double time() const { return now_; }
  const Path& path() const { return path_; }
  bool waitingForObstacle() const { return blocked_; }
  // By the latest odometry, above the encoders' noise (the threshold of settling).
  bool wheelsTurning() const { return std::abs(wr_) + std::abs(wl_) > 0.02; }
  void onObstacle(std::function<void(const ObstacleEvent&)> callback) { onObstacle_ = std::move(callback); }

  const Map& map() const { return map_; }
  const Planner& planner() const { return planner_; }
  const Ekf& ekf() const { return ekf_; }
  const GyroSequence& gyroSequence() const { return gyroSeq_; }
  const ScanObstacles& scanObstacles() const { return obstacles_; }

 private:
  enum class Phase { Idle, Moving, Settling };
  // Why the sensors cannot be trusted now (into buf), or false when they can.
  bool sensorFault(char* buf, size_t size) const;
  Result<> checkSensors() const;
  ActionStatus fail();  // failure_ holds the reason
  void readSensors(double dt);
  void readScans();
  void command(double v, double w);
  void begin(const Pose2& target);

  const Map& map_;
  CanBus& bus_;
  std::array<LaserScanner*, 2> scanners_;
  PlatformConfig cfg_;
  Planner planner_;
  Ekf ekf_;
  MotionExecutor motion_;
  ScanObstacles obstacles_;
  GyroSequence gyroSeq_;
  std::function<void(const ObstacleEvent&)> onObstacle_;

  Phase phase_ = Phase::Idle;
  double now_ = 0, lastOdo_ = 0, lastGyro_ = 0, settleSince_ = 0;
  std::array<double, 2> lastScan_{};
  double wr_ = 0, wl_ = 0;  // latest measured wheel speeds
  bool blocked_ = false;
  double blockedSince_ = 0, clearSince_ = 0;
  Pose2 target_;
  Path path_;
  Deviation deviation_;
  LaserScan scan_;  // scratch for the scan being read
  std::array<Detection, 64> detections_{};
  std::array<char, 200> failure_{};
};

}  // namespace labseq::platform
