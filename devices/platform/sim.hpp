// Simulated platform: differential drive with wheel slip, drive and gyro nodes on a CAN bus,
// two laser scanners (front, back) that ray-cast the map's walls, the reflectors and the
// obstacles. Ground truth is kept for tests; the robot sees only CAN frames and raw scans.
#pragma once

#include "devices/platform/can_bus.hpp"
#include "devices/platform/map.hpp"
#include "devices/platform/scan_scene.hpp"
#include "devices/platform/sim_scanner.hpp"

#include <array>
#include <random>

namespace labseq::platform {

struct SimConfig {
  double wheelRadius = 0.10, track = 0.50;  // true geometry (the EKF may know it imperfectly)
  double wheelAccel = 12.0;                 // rad/s^2, motor ramp limit
  double slipBiasSigma = 0.003;            // relative, per wheel, constant over a run
  double slipNoiseSigma = 0.01;            // relative, white per 10 ms
  double encoderSigma = 0.002;              // rad/s
  double gyroBias = 0.0005;                 // rad/s
  double gyroSigma = 0.002;                 // rad/s
  double sensorPeriod = 0.01;               // s, odometry and gyro frames
  double scanPeriod = 0.025;                // s, 40 Hz
  SimScannerConfig scanner;                 // both scanners: beams, field of view, range, noise, RSSI
  ScanSceneConfig scene;                    // reflector size
  double driveWatchdog = 0.1;               // s without a command: the drive stops by itself
  ScannerMount scanners[2] = {{0.30, 0.0, 0.0}, {-0.30, 0.0, M_PI}};
  uint32_t seed = 1;
};

class SimPlatform {
 public:
  SimPlatform(const Map& map, CanBus& port, SimConfig config = {});
  SimPlatform(const SimPlatform&) = delete;  // the scanners refer to this platform's scene
  SimPlatform& operator=(const SimPlatform&) = delete;

  void setPose(const Pose2& truth);
  // Advances the world by dt: motors follow the latest command, frames go out on the bus.
  void step(double dt);

  const Pose2& truth() const { return truth_; }
  double time() const { return time_; }
  bool driveStoppedByWatchdog() const { return watchdogTripped_; }
  double wheelSpeedRight() const { return wr_; }
  double wheelSpeedLeft() const { return wl_; }

  // A person or a trolley: a disc the scanners see. Returns its id (or -1 when all
  // ScanScene::kMaxDiscs are in use).
  int addObstacle(const Vec2& center, double radius) { return scene_.addObstacle(center, radius); }
  void removeObstacle(int id) { scene_.removeObstacle(id); }
  // A shiny object (a strip of foil) that reads as bright as a reflector where the map has none.
  void addSpuriousReflector(const Vec2& p) { scene_.addSpuriousReflector(p); }

  // Fault injection: the gyro's sequence counter advances by `step` per frame (1: healthy,
  // 0: the node resends a stale sample, 3: two frames lost between every two).
  void setGyroSequenceStep(uint8_t step) { gyroSeqStep_ = step; }

  // The two scanners as the robot sees them: 0 front, 1 back (SimConfig::scanners).
  SimScanner& scanner(int k) { return scanners_[static_cast<size_t>(k & 1)]; }
  const ScanScene& scene() const { return scene_; }

 private:
  void receiveCommands();

  SimConfig cfg_;
  CanBus& bus_;
  ScanScene scene_;
  std::array<SimScanner, 2> scanners_;

  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Pose2 truth_;
  double time_ = 0, nextSensor_ = 0, nextScan_ = 0, lastCommand_ = 0;
  double targetR_ = 0, targetL_ = 0, wr_ = 0, wl_ = 0, slipR_ = 0, slipL_ = 0, turnRate_ = 0;
  bool watchdogTripped_ = false;
  uint8_t gyroSeq_ = 0, gyroSeqStep_ = 1;
};

}  // namespace labseq::platform
