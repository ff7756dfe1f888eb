#include "devices/platform/mobile_platform.hpp"

#include "devices/platform/can_protocol.hpp"

#include <cmath>
#include <cstdio>

namespace labseq::platform {

MobilePlatform::MobilePlatform(const Map& map, CanBus& bus, LaserScanners& lasers, PlatformConfig config)
    : map_(map), bus_(bus), lasers_(lasers), cfg_(config), planner_(Planner::build(map, config.planner)),
      ekf_(config.ekf), motion_(config.motion) {
  setPose({}, 1.0, 1.0);
}

void MobilePlatform::setPose(const Pose2& pose, double sigmaXy, double sigmaPhi) {
  std::vector<Vec2> landmarks;
  for (const Reflector& r : map_.reflectors()) landmarks.push_back(r.position);
  ekf_.reset(pose, sigmaXy, sigmaPhi, landmarks);
}

Result<> MobilePlatform::checkSensors() const {
  char buf[160];
  if (now_ - lastOdo_ > cfg_.sensorTimeout) {
    std::snprintf(buf, sizeof buf, "CAN fault: no odometry frame (id 0x%03X) for %.3f s (limit %.3f s)",
                  can::kOdometry, now_ - lastOdo_, cfg_.sensorTimeout);
    return Error{ErrorCode::Fault, buf};
  }
  if (now_ - lastGyro_ > cfg_.sensorTimeout) {
    std::snprintf(buf, sizeof buf, "CAN fault: no gyro frame (id 0x%03X) for %.3f s (limit %.3f s)", can::kGyro,
                  now_ - lastGyro_, cfg_.sensorTimeout);
    return Error{ErrorCode::Fault, buf};
  }
  return {};
}

void MobilePlatform::begin(const Pose2& target) {
  target_ = target;
  phase_ = Phase::Moving;
  blocked_ = false;
  failure_[0] = '\0';
}

Result<> MobilePlatform::startMove(std::string_view name) {
  const Station* s = map_.station(name);
  if (!s) {
    std::string known;
    for (const Station& st : map_.stations()) known += (known.empty() ? "" : ", ") + st.name;
    return Error{ErrorCode::Invalid, "unknown station '" + std::string(name) + "' (known: " + known + ")"};
  }
  return startMoveTo(s->pose);
}

Result<> MobilePlatform::startMoveTo(const Pose2& goal) {
  if (phase_ != Phase::Idle) return Error{ErrorCode::Refused, "platform is busy with another motion"};
  if (Result<> s = checkSensors(); !s) return s;
  const Pose2 p = ekf_.pose();
  auto path = planner_.plan(p.position(), goal.position());
  if (!path) return path.error();
  path_ = std::move(*path);
  motion_.clear();
  motion_.reserve(2 * path_.points.size() + 1);
  for (size_t i = 0; i + 1 < path_.points.size(); ++i) {
    const Vec2 d = path_.points[i + 1] - path_.points[i];
    if (d.norm() < 1e-4) continue;  // already there: only the final turn remains
    const double heading = std::atan2(d.y(), d.x());
    motion_.addTurn(heading);
    motion_.addDrive(path_.points[i], path_.points[i + 1], heading, 1);
  }
  motion_.addTurn(goal.phi);
  begin(goal);
  return {};
}

Result<> MobilePlatform::startForward(double distance) {
  if (phase_ != Phase::Idle) return Error{ErrorCode::Refused, "platform is busy with another motion"};
  if (!(std::abs(distance) <= cfg_.maxForward))
    return Error{ErrorCode::Invalid, "forward distance " + std::to_string(distance) + " m exceeds the limit of " +
                 std::to_string(cfg_.maxForward) + " m"};
  if (Result<> s = checkSensors(); !s) return s;
  const Pose2 p = ekf_.pose();
  const Vec2 h(std::cos(p.phi), std::sin(p.phi));
  const Vec2 goal = p.position() + distance * h;
  if (!planner_.segmentFree(p.position(), goal) || !planner_.pointFree(goal)) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "forward %.3f m from (%.3f m, %.3f m) would bring the platform (radius %.3f m) into an obstacle",
                  distance, p.x, p.y, planner_.radius());
    return Error{ErrorCode::Refused, buf};
  }
  path_ = Path{{p.position(), goal}, std::abs(distance)};
  motion_.clear();
  motion_.addDrive(p.position(), goal, p.phi, distance >= 0 ? 1 : -1);
  motion_.addTurn(p.phi);
  begin({goal.x(), goal.y(), p.phi});
  return {};
}

void MobilePlatform::halt() {
  if (phase_ == Phase::Idle) return;
  bus_.send(can::driveStop(1));
  motion_.clear();
  phase_ = Phase::Idle;
  blocked_ = false;
}

void MobilePlatform::command(double v, double w) {
  const double r = cfg_.ekf.wheelRadius, b = cfg_.ekf.track;
  bus_.send(can::driveCommand((v + 0.5 * b * w) / r, (v - 0.5 * b * w) / r));
}

void MobilePlatform::readSensors(double dt) {
  ekf_.predict(dt);
  CanFrame f;
  bool odo = false, gyro = false;
  double rate = 0;
  while (bus_.receive(f)) {
    if (can::decodeWheels(f, can::kOdometry, wr_, wl_)) odo = true;
    else if (can::decodeGyro(f, rate)) gyro = true;
  }
  if (odo) {
    lastOdo_ = now_;
    ekf_.updateWheels(wr_, wl_);
  }
  if (gyro) {
    lastGyro_ = now_;
    ekf_.updateGyro(rate);
  }
  const int n = lasers_.takeScan(scan_.data(), static_cast<int>(scan_.size()));
  if (n > 0) ekf_.updateReflectors(scan_.data(), n);
}

ActionStatus MobilePlatform::fail() {
  bus_.send(can::driveStop(2));
  motion_.clear();
  phase_ = Phase::Idle;
  blocked_ = false;
  return ActionStatus::Failed;
}

ActionStatus MobilePlatform::step(double dt) {
  now_ += dt;
  readSensors(dt);
  if (phase_ == Phase::Idle) {
    command(0, 0);  // keeps the drive's own watchdog fed while standing
    return ActionStatus::Idle;
  }
  for (const auto& [id, last] : {std::pair{can::kOdometry, lastOdo_}, std::pair{can::kGyro, lastGyro_}})
    if (now_ - last > cfg_.sensorTimeout) {
      std::snprintf(failure_.data(), failure_.size(),
                    "CAN fault: no %s frame (id 0x%03X) for %.3f s (limit %.3f s); platform stopped",
                    id == can::kGyro ? "gyro" : "odometry", id, now_ - last, cfg_.sensorTimeout);
      return fail();
    }

  const Pose2 p = ekf_.pose();
  if (phase_ == Phase::Moving) {
    const double radius = planner_.radius();
    const bool seen = lasers_.obstacleIn(motion_.corridor(p, radius, cfg_.obstacleLookahead));
    if (seen) clearSince_ = now_;
    if (seen && !blocked_) {
      blocked_ = true;
      blockedSince_ = now_;
      motion_.pause();
      if (onObstacle_) onObstacle_({ObstacleEvent::Blocked, now_, p});
    }
    if (blocked_) {
      if (now_ - blockedSince_ > cfg_.obstacleTimeout) {
        std::snprintf(failure_.data(), failure_.size(), "obstacle in the path for %.1f s at (%.3f m, %.3f m); motion aborted",
                      now_ - blockedSince_, p.x, p.y);
        return fail();
      }
      if (!seen && now_ - clearSince_ >= cfg_.obstacleClearTime) {
        blocked_ = false;
        if (onObstacle_) onObstacle_({ObstacleEvent::Cleared, now_, p});
      } else {
        command(0, 0);
        return ActionStatus::Running;
      }
    }
    double v = 0, w = 0;
    if (motion_.step(p, dt, v, w)) {
      command(v, w);
      return ActionStatus::Running;
    }
    phase_ = Phase::Settling;
    settleSince_ = now_;
  }
  // Settling: stand still until the wheels stopped and the estimate had time to refine.
  command(0, 0);
  if (std::abs(wr_) + std::abs(wl_) > 0.02) settleSince_ = now_;
  if (now_ - settleSince_ < cfg_.settleTime) return ActionStatus::Running;
  const double c = std::cos(target_.phi), s = std::sin(target_.phi);
  const Vec2 d = p.position() - target_.position();
  deviation_.dx = c * d.x() + s * d.y();
  deviation_.dy = -s * d.x() + c * d.y();
  deviation_.dphi = wrapAngle(p.phi - target_.phi);
  deviation_.target = target_;
  deviation_.estimate = p;
  deviation_.covariance = ekf_.poseCovariance();
  phase_ = Phase::Idle;
  return ActionStatus::Succeeded;
}

}  // namespace labseq::platform
