#include "platform/sim.hpp"

#include "platform/can_protocol.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::platform {

SimPlatform::SimPlatform(const Map& map, CanBus& port, SimConfig config)
    : cfg_(config), bus_(port), occluders_(Planner::build(map.polygons(), std::vector<std::string>(map.obstacles().size(), "static"), 0.0)), rng_(config.seed) {
  for (const Reflector& r : map.reflectors()) reflectors_.push_back(r.position);
  slip_r_ = cfg_.slip_bias_sigma * normal_(rng_);
  slip_l_ = cfg_.slip_bias_sigma * normal_(rng_);
}

void SimPlatform::set_pose(const Pose2& truth) { truth_ = truth; }

int SimPlatform::add_obstacle(const Vec2& center, double radius) {
  for (int i = 0; i < kMaxObstacles; ++i)
    if (!obstacles_[static_cast<size_t>(i)].used) {
      obstacles_[static_cast<size_t>(i)] = {center, radius, true};
      return i;
    }
  return -1;
}

void SimPlatform::remove_obstacle(int id) {
  if (id >= 0 && id < kMaxObstacles) obstacles_[static_cast<size_t>(id)].used = false;
}

void SimPlatform::add_spurious_reflector(const Vec2& p) {
  if (extra_count_ < kMaxExtraReflectors) extra_[static_cast<size_t>(extra_count_++)] = p;
}

void SimPlatform::receive_commands() {
  CanFrame f;
  while (bus_.receive(f)) {
    double r = 0, l = 0;
    if (can::decode_wheels(f, can::kDriveCommand, r, l)) {
      target_r_ = r;
      target_l_ = l;
      last_command_ = time_;
      watchdog_tripped_ = false;
    } else if (f.id == can::kDriveStop) {
      target_r_ = target_l_ = 0;
    }
  }
  if (time_ - last_command_ > cfg_.drive_watchdog) {
    target_r_ = target_l_ = 0;
    watchdog_tripped_ = true;
  }
}

void SimPlatform::step(double dt) {
  time_ += dt;
  receive_commands();
  const double dw = cfg_.wheel_accel * dt;
  wr_ += std::clamp(target_r_ - wr_, -dw, dw);
  wl_ += std::clamp(target_l_ - wl_, -dw, dw);

  // Ground speeds differ from the wheel speeds by slip.
  const double sn = cfg_.slip_noise_sigma * std::sqrt(dt / 0.01);
  const double vr = cfg_.wheel_radius * wr_ * (1 + slip_r_ + sn * normal_(rng_));
  const double vl = cfg_.wheel_radius * wl_ * (1 + slip_l_ + sn * normal_(rng_));
  const double v = 0.5 * (vr + vl), w = (vr - vl) / cfg_.track;
  const double mid = truth_.phi + 0.5 * w * dt;
  truth_.x += v * dt * std::cos(mid);
  truth_.y += v * dt * std::sin(mid);
  truth_.phi = wrap_angle(truth_.phi + w * dt);
  turn_rate_ = w;

  if (time_ + 1e-9 >= next_sensor_) {
    next_sensor_ += cfg_.sensor_period;
    bus_.send(can::odometry(wr_ + cfg_.encoder_sigma * normal_(rng_), wl_ + cfg_.encoder_sigma * normal_(rng_)));
    bus_.send(can::gyro(turn_rate_ + cfg_.gyro_bias + cfg_.gyro_sigma * normal_(rng_), gyro_seq_++));
  }
  if (time_ + 1e-9 >= next_scan_) {
    next_scan_ += cfg_.scan_period;
    scan();
  }
}

void SimPlatform::scan() {
  scan_count_ = 0;
  const double c = std::cos(truth_.phi), s = std::sin(truth_.phi);
  auto see = [&](const Vec2& f) {
    for (int k = 0; k < 2; ++k) {
      const ScannerMount& m = cfg_.scanners[k];
      const Vec2 sp(truth_.x + c * m.x - s * m.y, truth_.y + s * m.x + c * m.y);
      const Vec2 d = f - sp;
      const double range = d.norm();
      const double bearing = wrap_angle(std::atan2(d.y(), d.x()) - truth_.phi - m.theta);
      if (range > cfg_.laser_range || range < 0.05 || std::abs(bearing) > M_PI / 2) continue;
      if (!occluders_.segment_free(sp, f)) continue;
      bool hidden = false;
      for (const Disc& o : obstacles_)
        hidden = hidden || (o.used && point_segment_distance(o.c, sp, f) < o.r);
      if (hidden || scan_count_ >= kMaxDetections) continue;
      scan_[static_cast<size_t>(scan_count_++)] = {range + cfg_.range_sigma * normal_(rng_),
                                                   wrap_angle(bearing + cfg_.bearing_sigma * normal_(rng_)),
                                                   static_cast<uint8_t>(k)};
    }
  };
  for (const Vec2& f : reflectors_) see(f);
  for (int i = 0; i < extra_count_; ++i) see(extra_[static_cast<size_t>(i)]);
  scan_new_ = true;
}

int SimPlatform::take_scan(Detection* out, int max) {
  if (!scan_new_) return -1;
  scan_new_ = false;
  const int n = std::min(max, scan_count_);
  std::copy_n(scan_.begin(), n, out);
  return n;
}

bool SimPlatform::obstacle_in(const Corridor& k) const {
  const double c = std::cos(truth_.phi), s = std::sin(truth_.phi);
  for (const Disc& o : obstacles_) {
    if (!o.used) continue;
    const Vec2 d = o.c - truth_.position();
    const Vec2 local(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
    if (local.norm() > cfg_.laser_range) continue;
    // Disc against rectangle: distance from the centre to the clamped point.
    const Vec2 q(std::clamp(local.x(), k.x_min, k.x_max), std::clamp(local.y(), -k.half_width, k.half_width));
    if ((q - local).norm() <= o.r) return true;
  }
  return false;
}

}  // namespace labseq::platform
