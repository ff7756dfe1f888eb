// Simulated platform: differential drive with wheel slip, drive and gyro nodes on a CAN bus,
// two laser scanners that see reflectors and obstacles. Ground truth is kept for tests.
#pragma once

#include "devices/platform/can_bus.hpp"
#include "devices/platform/lasers.hpp"
#include "devices/platform/map.hpp"
#include "devices/platform/planner.hpp"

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
  double rangeSigma = 0.004;                // m
  double bearingSigma = 0.002;              // rad
  double laserRange = 15.0;                 // m
  double sensorPeriod = 0.01;               // s, odometry and gyro frames
  double scanPeriod = 0.025;                // s, 40 Hz
  double driveWatchdog = 0.1;               // s without a command: the drive stops by itself
  ScannerMount scanners[2] = {{0.30, 0.0, 0.0}, {-0.30, 0.0, M_PI}};
  uint32_t seed = 1;
};

class SimPlatform : public LaserScanners {
 public:
  static constexpr int kMaxObstacles = 16, kMaxExtraReflectors = 8, kMaxDetections = 64;

  SimPlatform(const Map& map, CanBus& port, SimConfig config = {});

  void setPose(const Pose2& truth);
  // Advances the world by dt: motors follow the latest command, frames go out on the bus.
  void step(double dt);

  const Pose2& truth() const { return truth_; }
  double time() const { return time_; }
  bool driveStoppedByWatchdog() const { return watchdogTripped_; }
  double wheelSpeedRight() const { return wr_; }
  double wheelSpeedLeft() const { return wl_; }

  // A person or a trolley: a disc the scanners see. Returns its id (or -1 when full).
  int addObstacle(const Vec2& center, double radius);
  void removeObstacle(int id);
  // A shiny object the scanners take for a reflector although the map has none there.
  void addSpuriousReflector(const Vec2& p);

  int takeScan(Detection* out, int max) override;
  bool obstacleIn(const Corridor& corridor) const override;

 private:
  void receiveCommands();
  void scan();

  SimConfig cfg_;
  CanBus& bus_;
  Planner occluders_;  // the static map at radius 0, for line-of-sight tests
  std::vector<Vec2> reflectors_;
  std::array<Vec2, kMaxExtraReflectors> extra_{};
  int extraCount_ = 0;
  struct Disc {
    Vec2 c;
    double r;
    bool used;
  };
  std::array<Disc, kMaxObstacles> obstacles_{};

  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Pose2 truth_;
  double time_ = 0, nextSensor_ = 0, nextScan_ = 0, lastCommand_ = 0;
  double targetR_ = 0, targetL_ = 0, wr_ = 0, wl_ = 0, slipR_ = 0, slipL_ = 0, turnRate_ = 0;
  bool watchdogTripped_ = false;
  uint8_t gyroSeq_ = 0;
  std::array<Detection, kMaxDetections> scan_{};
  int scanCount_ = 0;
  bool scanNew_ = false;
};

}  // namespace labseq::platform
