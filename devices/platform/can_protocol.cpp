#include "devices/platform/can_protocol.hpp"

#include <cmath>
#include <limits>

namespace labseq::platform::can {
namespace {

int32_t toFixed(double v, double scale) {
  const double q = std::round(v / scale);
  constexpr double lo = std::numeric_limits<int32_t>::min(), hi = std::numeric_limits<int32_t>::max();
  return static_cast<int32_t>(std::isfinite(q) ? std::fmin(std::fmax(q, lo), hi) : 0);
}

void put32(uint8_t* p, int32_t v) {
  const auto u = static_cast<uint32_t>(v);
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(u >> (8 * i));
}

int32_t get32(const uint8_t* p) {
  uint32_t u = 0;
  for (int i = 0; i < 4; ++i) u |= static_cast<uint32_t>(p[i]) << (8 * i);
  return static_cast<int32_t>(u);
}

CanFrame wheels(uint32_t id, double r, double l) {
  CanFrame f;
  f.id = id;
  f.dlc = 8;
  put32(f.data, toFixed(r, kWheelScale));
  put32(f.data + 4, toFixed(l, kWheelScale));
  return f;
}

}  // namespace

CanFrame driveCommand(double r, double l) { return wheels(kDriveCommand, r, l); }
CanFrame odometry(double r, double l) { return wheels(kOdometry, r, l); }

CanFrame driveStop(uint8_t reason) {
  CanFrame f;
  f.id = kDriveStop;
  f.dlc = 1;
  f.data[0] = reason;
  return f;
}

CanFrame gyro(double rate, uint8_t sequence) {
  CanFrame f;
  f.id = kGyro;
  f.dlc = 5;
  put32(f.data, toFixed(rate, kGyroScale));
  f.data[4] = sequence;
  return f;
}

bool decodeWheels(const CanFrame& f, uint32_t id, double& r, double& l) {
  if (f.id != id || f.dlc != 8) return false;
  r = get32(f.data) * kWheelScale;
  l = get32(f.data + 4) * kWheelScale;
  return true;
}

bool decodeGyro(const CanFrame& f, double& rate) {
  uint8_t sequence = 0;
  return decodeGyro(f, rate, sequence);
}

bool decodeGyro(const CanFrame& f, double& rate, uint8_t& sequence) {
  if (f.id != kGyro || f.dlc != 5) return false;
  rate = get32(f.data) * kGyroScale;
  sequence = f.data[4];
  return true;
}

}  // namespace labseq::platform::can
