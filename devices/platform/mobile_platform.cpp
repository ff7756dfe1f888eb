#include "devices/platform/mobile_platform.hpp"

#include "devices/platform/can_protocol.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace labseq::platform {

MobilePlatform::MobilePlatform(const Map& map, CanBus& bus, LaserScanner& front, LaserScanner& back, PlatformConfig config)
    : map_(map), bus_(bus), scanners_{&front, &back}, cfg_(config), planner_(Planner::build(map, config.planner)),
      ekf_(config.ekf), motion_(config.motion), obstacles_(map, config.obstacles) {
  setPose({}, 1.0, 1.0);
}

void MobilePlatform::setPose(const Pose2& pose, double sigmaXy, double sigmaPhi) {
  std::vector<Vec2> landmarks;
  for (const Reflector& r : map_.reflectors()) landmarks.push_back(r.position);
  ekf_.reset(pose, sigmaXy, sigmaPhi, landmarks);
}

namespace {

const char* healthText(ScannerHealth h) {
  switch (h) {
    case ScannerHealth::Ok: return "ok";
    case ScannerHealth::Silent: return "silent";
    case ScannerHealth::BadFrame: return "bad frames";
    case ScannerHealth::Disconnected: return "disconnected";
    case ScannerHealth::OutOfRange: return "values out of range";
  }
  return "unknown state";
}

const char* const kScannerName[2] = {"front", "back"};

}  // namespace

bool MobilePlatform::sensorFault(char* buf, size_t size) const {
  if (now_ - lastOdo_ > cfg_.sensorTimeout) {
    std::snprintf(buf, size, "CAN fault: no odometry frame (id 0x%03X) for %.3f s (limit %.3f s)", can::kOdometry,
                  now_ - lastOdo_, cfg_.sensorTimeout);
    return true;
  }
  if (now_ - lastGyro_ > cfg_.sensorTimeout) {
    if (gyroSeq_.irregularInWindow() > 0)
      std::snprintf(buf, size, "CAN fault: no fresh gyro frame (id 0x%03X) for %.3f s (limit %.3f s; stale frames repeat sequence %u)",
                    can::kGyro, now_ - lastGyro_, cfg_.sensorTimeout, gyroSeq_.last());
    else
      std::snprintf(buf, size, "CAN fault: no gyro frame (id 0x%03X) for %.3f s (limit %.3f s)", can::kGyro, now_ - lastGyro_,
                    cfg_.sensorTimeout);
    return true;
  }
  if (gyroSeq_.irregularInWindow() > cfg_.gyroMaxIrregular) {
    std::snprintf(buf, size,
                  "CAN fault: gyro stream broken (id 0x%03X): %d frames lost or stale within %.1f s (limit %d; last gap %u -> %u)",
                  can::kGyro, gyroSeq_.irregularInWindow(), gyroSeq_.windowSeconds, cfg_.gyroMaxIrregular, gyroSeq_.lastGapFrom(),
                  gyroSeq_.lastGapTo());
    return true;
  }
  for (size_t k = 0; k < 2; ++k) {
    if (const ScannerHealth h = scanners_[k]->health(); h != ScannerHealth::Ok) {
      char detail[160];
      scanners_[k]->healthDetail(detail, sizeof detail);
      std::snprintf(buf, size, "laser scanner %s: %s%s%s%s", kScannerName[k], healthText(h), detail[0] ? " (" : "", detail,
                    detail[0] ? ")" : "");
      return true;
    }
    if (now_ - lastScan_[k] > cfg_.scanTimeout) {
      std::snprintf(buf, size, "laser scanner %s: no scan for %.3f s (limit %.3f s)", kScannerName[k], now_ - lastScan_[k],
                    cfg_.scanTimeout);
      return true;
    }
  }
  return false;
}

Result<> MobilePlatform::checkSensors() const {
  char buf[200];
  if (sensorFault(buf, sizeof buf)) return Error{ErrorCode::Fault, buf};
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
  double rate = 0, sample = 0;
  uint8_t sequence = 0;
  while (bus_.receive(f)) {
    if (can::decodeWheels(f, can::kOdometry, wr_, wl_)) odo = true;
    else if (can::decodeGyro(f, sample, sequence) && gyroSeq_.accept(sequence, now_) == GyroSequence::Verdict::Fresh) {
      rate = sample;
      gyro = true;
    }
  }
  if (odo) {
    lastOdo_ = now_;
    ekf_.updateWheels(wr_, wl_);
  }
  if (gyro) {
    lastGyro_ = now_;
    ekf_.updateGyro(rate);
  }
  readScans();
}

// Each new scan: its reflectors for the EKF, its unexplained points for the obstacle test.
void MobilePlatform::readScans() {
  int n = 0;
  for (size_t k = 0; k < 2; ++k) {
    if (!scanners_[k]->takeScan(scan_)) continue;
    lastScan_[k] = now_;
    n += extractReflectors(scan_, static_cast<uint8_t>(k), cfg_.reflectors, detections_.data() + n,
                           static_cast<int>(detections_.size()) - n);
    obstacles_.update(static_cast<int>(k), scan_, cfg_.ekf.scanners[k], ekf_.pose());
  }
  if (n > 0) ekf_.updateReflectors(detections_.data(), n);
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
  if (sensorFault(failure_.data(), failure_.size() - 20)) {
    std::strcat(failure_.data(), "; platform stopped");
    return fail();
  }

  const Pose2 p = ekf_.pose();
  if (phase_ == Phase::Moving) {
    const double radius = planner_.radius();
    const bool seen = obstacles_.in(motion_.corridor(p, radius, cfg_.obstacleLookahead), p);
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
