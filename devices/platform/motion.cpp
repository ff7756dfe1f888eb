#include "platform/motion.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::platform {

void MotionExecutor::clear() {
  legs_.clear();
  leg_ = 0;
  leg_started_ = false;
  speed_ = 0;
  integral_ = 0;
}

void MotionExecutor::next_leg() {
  ++leg_;
  leg_started_ = false;
}

void MotionExecutor::pause() {
  leg_started_ = false;
  speed_ = 0;
}

// Trapezoid: accelerate at a from the last command, never faster than v_max, and slow enough to
// brake to zero at a over the remaining distance; at least the creep speed until the line.
static double profile(double last, double remaining, double vmax, double a, double creep, double dt) {
  const double v = std::min({vmax, last + a * dt, std::sqrt(2.0 * a * std::max(remaining, 0.0))});
  return std::max(v, creep);
}

bool MotionExecutor::step(const Pose2& p, double dt, double& v, double& w) {
  v = w = 0;
  while (!done()) {
    const Leg& leg = legs_[leg_];
    if (leg.kind == Leg::Turn) {
      const double err = wrap_angle(leg.heading - p.phi);
      if (!leg_started_) {
        leg_started_ = true;
        turn_sign_ = err >= 0 ? 1 : -1;
        if (std::abs(err) < cfg_.heading_tolerance) {
          next_leg();
          continue;
        }
      }
      if ((err >= 0 ? 1 : -1) != turn_sign_ || std::abs(err) < 1e-6) {  // crossed the target heading
        speed_ = 0;
        next_leg();
        return !done();
      }
      speed_ = profile(speed_, std::abs(err), cfg_.w_max, cfg_.alpha_max, cfg_.w_creep, dt);
      w = turn_sign_ * speed_;
      return true;
    }
    // Drive leg.
    if (!leg_started_) {
      leg_started_ = true;
      integral_ = 0;
    }
    const Vec2 h(std::cos(leg.heading), std::sin(leg.heading));
    const Vec2 u = leg.dir * h;
    const Vec2 rel = p.position() - leg.a;
    const double length = (leg.b - leg.a).norm();
    const double remaining = length - rel.dot(u);
    if (remaining <= 0) {  // crossed the perpendicular through the target
      speed_ = 0;
      next_leg();
      return !done();
    }
    speed_ = profile(speed_, remaining, cfg_.v_max, cfg_.a_max, cfg_.v_creep, dt);
    v = leg.dir * speed_;
    // PI on the cross-track error (left of the heading positive) gives the heading setpoint.
    const double cross_err = cross(h, rel);
    integral_ = std::clamp(integral_ + cross_err * dt, -0.05, 0.05);
    const double lateral = cfg_.k_cross * cross_err + cfg_.ki_cross * integral_;
    const double heading_err = wrap_angle(p.phi - leg.heading);
    const double desired = -leg.dir * std::atan(lateral);
    w = std::clamp(cfg_.k_heading * (desired - heading_err), -cfg_.w_max, cfg_.w_max);
    return true;
  }
  return false;
}

Corridor MotionExecutor::corridor(const Pose2& p, double radius, double lookahead) const {
  const Leg* leg = current();
  if (!leg || leg->kind == Leg::Turn) return {-radius - 0.05, radius + 0.05, radius + 0.05};
  // Braking distance from full speed, but not past the target: the corridor does not shrink
  // while paused (no stop/go flicker) and ignores what stands beyond the stop line.
  const Vec2 u = leg->dir * Vec2(std::cos(leg->heading), std::sin(leg->heading));
  const double remaining = std::max(0.0, (leg->b - leg->a).norm() - (p.position() - leg->a).dot(u));
  const double reach = radius + lookahead + std::min(cfg_.v_max * cfg_.v_max / (2 * cfg_.a_max), remaining);
  return leg->dir > 0 ? Corridor{0, reach, radius} : Corridor{-reach, 0, radius};
}

}  // namespace labseq::platform
