// Simulated platform: differential drive with wheel slip, drive and gyro nodes on a CAN bus,
// two laser scanners that see reflectors and obstacles. Ground truth is kept for tests.
#pragma once

#include "platform/can_bus.hpp"
#include "platform/lasers.hpp"
#include "platform/map.hpp"
#include "platform/planner.hpp"

#include <array>
#include <random>

namespace labseq::platform {

struct SimConfig {
  double wheel_radius = 0.10, track = 0.50;  // true geometry (the EKF may know it imperfectly)
  double wheel_accel = 12.0;                 // rad/s^2, motor ramp limit
  double slip_bias_sigma = 0.003;            // relative, per wheel, constant over a run
  double slip_noise_sigma = 0.01;            // relative, white per 10 ms
  double encoder_sigma = 0.002;              // rad/s
  double gyro_bias = 0.0005;                 // rad/s
  double gyro_sigma = 0.002;                 // rad/s
  double range_sigma = 0.004;                // m
  double bearing_sigma = 0.002;              // rad
  double laser_range = 15.0;                 // m
  double sensor_period = 0.01;               // s, odometry and gyro frames
  double scan_period = 0.025;                // s, 40 Hz
  double drive_watchdog = 0.1;               // s without a command: the drive stops by itself
  ScannerMount scanners[2] = {{0.30, 0.0, 0.0}, {-0.30, 0.0, M_PI}};
  uint32_t seed = 1;
};

class SimPlatform : public LaserScanners {
 public:
  static constexpr int kMaxObstacles = 16, kMaxExtraReflectors = 8, kMaxDetections = 64;

  SimPlatform(const Map& map, CanBus& port, SimConfig config = {});

  void set_pose(const Pose2& truth);
  // Advances the world by dt: motors follow the latest command, frames go out on the bus.
  void step(double dt);

  const Pose2& truth() const { return truth_; }
  double time() const { return time_; }
  bool drive_stopped_by_watchdog() const { return watchdog_tripped_; }
  double wheel_speed_right() const { return wr_; }
  double wheel_speed_left() const { return wl_; }

  // A person or a trolley: a disc the scanners see. Returns its id (or -1 when full).
  int add_obstacle(const Vec2& center, double radius);
  void remove_obstacle(int id);
  // A shiny object the scanners take for a reflector although the map has none there.
  void add_spurious_reflector(const Vec2& p);

  int take_scan(Detection* out, int max) override;
  bool obstacle_in(const Corridor& corridor) const override;

 private:
  void receive_commands();
  void scan();

  SimConfig cfg_;
  CanBus& bus_;
  Planner occluders_;  // the static map at radius 0, for line-of-sight tests
  std::vector<Vec2> reflectors_;
  std::array<Vec2, kMaxExtraReflectors> extra_{};
  int extra_count_ = 0;
  struct Disc {
    Vec2 c;
    double r;
    bool used;
  };
  std::array<Disc, kMaxObstacles> obstacles_{};

  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Pose2 truth_;
  double time_ = 0, next_sensor_ = 0, next_scan_ = 0, last_command_ = 0;
  double target_r_ = 0, target_l_ = 0, wr_ = 0, wl_ = 0, slip_r_ = 0, slip_l_ = 0, turn_rate_ = 0;
  bool watchdog_tripped_ = false;
  uint8_t gyro_seq_ = 0;
  std::array<Detection, kMaxDetections> scan_{};
  int scan_count_ = 0;
  bool scan_new_ = false;
};

}  // namespace labseq::platform
