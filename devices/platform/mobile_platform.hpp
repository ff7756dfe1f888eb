// The mobile platform engine: EKF localization on CAN odometry, gyro and laser reflectors,
// path planning on the lab map, motion execution, CAN watchdog and obstacle stops.
// Actions follow docs/CONVENTIONS.md: start_*() validates and refuses with an error (nothing
// moves), step(dt) advances one control period without allocating, halt() stops.
#pragma once

#include "platform/can_bus.hpp"
#include "platform/ekf.hpp"
#include "platform/lasers.hpp"
#include "platform/map.hpp"
#include "platform/motion.hpp"
#include "platform/planner.hpp"
#include "platform/result.hpp"

#include <array>
#include <functional>
#include <string_view>

namespace labseq::platform {

enum class ActionStatus { Idle, Running, Succeeded, Failed };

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
  double sensor_timeout = 0.05;      // s: an odometry or gyro frame older than this is a fault
  double obstacle_timeout = 30.0;    // s waiting for an obstacle before the action fails
  double obstacle_clear_time = 0.5;  // s the corridor must stay free before resuming
  double obstacle_lookahead = 0.30;  // m checked beyond the footprint and the braking distance
  double settle_time = 0.30;         // s standing still before the deviation is taken
  double max_forward = 5.0;          // m, largest |distance| for forward()
};

class MobilePlatform {
 public:
  MobilePlatform(const Map& map, CanBus& bus, LaserScanners& lasers, PlatformConfig config = {});

  // Initial localization (e.g. at the charger) with 1-sigma uncertainties.
  void set_pose(const Pose2& pose, double sigma_xy = 0.01, double sigma_phi = 0.01);

  Status start_move(std::string_view station);  // `mobile move <device>`
  Status start_move_to(const Pose2& goal);
  Status start_forward(double distance);         // `mobile forward <distance>`, negative = back
  ActionStatus step(double dt);
  void halt();

  const Deviation& deviation() const { return deviation_; }  // valid after Succeeded
  const char* failure() const { return failure_.data(); }    // reason after Failed
  Pose2 pose() const { return ekf_.pose(); }                  // estimate at the last step
  Pose2 pose_now(double seconds_since_step) const { return ekf_.pose_ahead(seconds_since_step); }
  double time() const { return now_; }
  const Path& path() const { return path_; }
  bool waiting_for_obstacle() const { return blocked_; }
  void on_obstacle(std::function<void(const ObstacleEvent&)> callback) { on_obstacle_ = std::move(callback); }

  const Map& map() const { return map_; }
  const Planner& planner() const { return planner_; }
  const Ekf& ekf() const { return ekf_; }

 private:
  enum class Phase { Idle, Moving, Settling };
  Status check_sensors() const;
  ActionStatus fail();  // failure_ holds the reason
  void read_sensors(double dt);
  void command(double v, double w);
  void begin(const Pose2& target);

  const Map& map_;
  CanBus& bus_;
  LaserScanners& lasers_;
  PlatformConfig cfg_;
  Planner planner_;
  Ekf ekf_;
  MotionExecutor motion_;
  std::function<void(const ObstacleEvent&)> on_obstacle_;

  Phase phase_ = Phase::Idle;
  double now_ = 0, last_odo_ = 0, last_gyro_ = 0, settle_since_ = 0;
  double wr_ = 0, wl_ = 0;  // latest measured wheel speeds
  bool blocked_ = false;
  double blocked_since_ = 0, clear_since_ = 0;
  Pose2 target_;
  Path path_;
  Deviation deviation_;
  std::array<Detection, 64> scan_{};
  std::array<char, 200> failure_{};
};

}  // namespace labseq::platform
