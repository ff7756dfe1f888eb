#include "devices/platform/sim.hpp"

#include "devices/platform/can_protocol.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::platform {

SimPlatform::SimPlatform(const Map& map, CanBus& port, SimConfig config)
    : cfg_(config), bus_(port), occluders_(Planner::build(map.polygons(), std::vector<std::string>(map.obstacles().size(), "static"), 0.0)), rng_(config.seed) {
  for (const Reflector& r : map.reflectors()) reflectors_.push_back(r.position);
  slipR_ = cfg_.slipBiasSigma * normal_(rng_);
  slipL_ = cfg_.slipBiasSigma * normal_(rng_);
}

void SimPlatform::setPose(const Pose2& truth) { truth_ = truth; }

int SimPlatform::addObstacle(const Vec2& center, double radius) {
  for (int i = 0; i < kMaxObstacles; ++i)
    if (!obstacles_[static_cast<size_t>(i)].used) {
      obstacles_[static_cast<size_t>(i)] = {center, radius, true};
      return i;
    }
  return -1;
}

void SimPlatform::removeObstacle(int id) {
  if (id >= 0 && id < kMaxObstacles) obstacles_[static_cast<size_t>(id)].used = false;
}

void SimPlatform::addSpuriousReflector(const Vec2& p) {
  if (extraCount_ < kMaxExtraReflectors) extra_[static_cast<size_t>(extraCount_++)] = p;
}

void SimPlatform::receiveCommands() {
  CanFrame f;
  while (bus_.receive(f)) {
    double r = 0, l = 0;
    if (can::decodeWheels(f, can::kDriveCommand, r, l)) {
      targetR_ = r;
      targetL_ = l;
      lastCommand_ = time_;
      watchdogTripped_ = false;
    } else if (f.id == can::kDriveStop) {
      targetR_ = targetL_ = 0;
    }
  }
  if (time_ - lastCommand_ > cfg_.driveWatchdog) {
    targetR_ = targetL_ = 0;
    watchdogTripped_ = true;
  }
}

void SimPlatform::step(double dt) {
  time_ += dt;
  receiveCommands();
  const double dw = cfg_.wheelAccel * dt;
  wr_ += std::clamp(targetR_ - wr_, -dw, dw);
  wl_ += std::clamp(targetL_ - wl_, -dw, dw);

  // Ground speeds differ from the wheel speeds by slip.
  const double sn = cfg_.slipNoiseSigma * std::sqrt(dt / 0.01);
  const double vr = cfg_.wheelRadius * wr_ * (1 + slipR_ + sn * normal_(rng_));
  const double vl = cfg_.wheelRadius * wl_ * (1 + slipL_ + sn * normal_(rng_));
  const double v = 0.5 * (vr + vl), w = (vr - vl) / cfg_.track;
  const double mid = truth_.phi + 0.5 * w * dt;
  truth_.x += v * dt * std::cos(mid);
  truth_.y += v * dt * std::sin(mid);
  truth_.phi = wrapAngle(truth_.phi + w * dt);
  turnRate_ = w;

  if (time_ + 1e-9 >= nextSensor_) {
    nextSensor_ += cfg_.sensorPeriod;
    bus_.send(can::odometry(wr_ + cfg_.encoderSigma * normal_(rng_), wl_ + cfg_.encoderSigma * normal_(rng_)));
    bus_.send(can::gyro(turnRate_ + cfg_.gyroBias + cfg_.gyroSigma * normal_(rng_), gyroSeq_++));
  }
  if (time_ + 1e-9 >= nextScan_) {
    nextScan_ += cfg_.scanPeriod;
    scan();
  }
}

void SimPlatform::scan() {
  scanCount_ = 0;
  const double c = std::cos(truth_.phi), s = std::sin(truth_.phi);
  auto see = [&](const Vec2& f) {
    for (int k = 0; k < 2; ++k) {
      const ScannerMount& m = cfg_.scanners[k];
      const Vec2 sp(truth_.x + c * m.x - s * m.y, truth_.y + s * m.x + c * m.y);
      const Vec2 d = f - sp;
      const double range = d.norm();
      const double bearing = wrapAngle(std::atan2(d.y(), d.x()) - truth_.phi - m.theta);
      if (range > cfg_.laserRange || range < 0.05 || std::abs(bearing) > M_PI / 2) continue;
      if (!occluders_.segmentFree(sp, f)) continue;
      bool hidden = false;
      for (const Disc& o : obstacles_)
        hidden = hidden || (o.used && pointSegmentDistance(o.c, sp, f) < o.r);
      if (hidden || scanCount_ >= kMaxDetections) continue;
      scan_[static_cast<size_t>(scanCount_++)] = {range + cfg_.rangeSigma * normal_(rng_),
                                                   wrapAngle(bearing + cfg_.bearingSigma * normal_(rng_)),
                                                   static_cast<uint8_t>(k)};
    }
  };
  for (const Vec2& f : reflectors_) see(f);
  for (int i = 0; i < extraCount_; ++i) see(extra_[static_cast<size_t>(i)]);
  scanNew_ = true;
}

int SimPlatform::takeScan(Detection* out, int max) {
  if (!scanNew_) return -1;
  scanNew_ = false;
  const int n = std::min(max, scanCount_);
  std::copy_n(scan_.begin(), n, out);
  return n;
}

bool SimPlatform::obstacleIn(const Corridor& k) const {
  const double c = std::cos(truth_.phi), s = std::sin(truth_.phi);
  for (const Disc& o : obstacles_) {
    if (!o.used) continue;
    const Vec2 d = o.c - truth_.position();
    const Vec2 local(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
    if (local.norm() > cfg_.laserRange) continue;
    // Disc against rectangle: distance from the centre to the clamped point.
    const Vec2 q(std::clamp(local.x(), k.xMin, k.xMax), std::clamp(local.y(), -k.halfWidth, k.halfWidth));
    if ((q - local).norm() <= o.r) return true;
  }
  return false;
}

}  // namespace labseq::platform
