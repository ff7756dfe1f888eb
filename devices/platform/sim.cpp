#include "devices/platform/sim.hpp"

#include "devices/platform/can_protocol.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::platform {

SimPlatform::SimPlatform(const Map& map, CanBus& port, SimConfig config)
    : cfg_(config), bus_(port), scene_(map, config.scene),
      scanners_{SimScanner(scene_, config.scanners[0], config.scanner, config.seed * 2654435761u + 1),
                SimScanner(scene_, config.scanners[1], config.scanner, config.seed * 2654435761u + 2)},
      rng_(config.seed) {
  slipR_ = cfg_.slipBiasSigma * normal_(rng_);
  slipL_ = cfg_.slipBiasSigma * normal_(rng_);
}

void SimPlatform::setPose(const Pose2& truth) { truth_ = truth; }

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
    bus_.send(can::gyro(turnRate_ + cfg_.gyroBias + cfg_.gyroSigma * normal_(rng_), gyroSeq_));
    gyroSeq_ = static_cast<uint8_t>(gyroSeq_ + gyroSeqStep_);
  }
  if (time_ + 1e-9 >= nextScan_) {
    nextScan_ += cfg_.scanPeriod;
    for (SimScanner& k : scanners_) k.capture(truth_, time_);
  }
}

}  // namespace labseq::platform
