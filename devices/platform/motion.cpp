#include "devices/platform/motion.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::platform {

void MotionExecutor::clear() {
  legs_.clear();
  leg_ = 0;
  legStarted_ = false;
  speed_ = 0;
  integral_ = 0;
}

void MotionExecutor::nextLeg() {
  ++leg_;
  legStarted_ = false;
}

void MotionExecutor::pause() {
  legStarted_ = false;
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
      const double err = wrapAngle(leg.heading - p.phi);
      if (!legStarted_) {
        legStarted_ = true;
        turnSign_ = err >= 0 ? 1 : -1;
        if (std::abs(err) < cfg_.headingTolerance) {
          nextLeg();
          continue;
        }
      }
      if ((err >= 0 ? 1 : -1) != turnSign_ || std::abs(err) < 1e-6) {  // crossed the target heading
        speed_ = 0;
        nextLeg();
        return !done();
      }
      speed_ = profile(speed_, std::abs(err), cfg_.wMax, cfg_.alphaMax, cfg_.wCreep, dt);
      w = turnSign_ * speed_;
      return true;
    }
    // Drive leg.
    if (!legStarted_) {
      legStarted_ = true;
      integral_ = 0;
    }
    const Vec2 h(std::cos(leg.heading), std::sin(leg.heading));
    const Vec2 u = leg.dir * h;
    const Vec2 rel = p.position() - leg.a;
    const double length = (leg.b - leg.a).norm();
    const double remaining = length - rel.dot(u);
    if (remaining <= 0) {  // crossed the perpendicular through the target
      speed_ = 0;
      nextLeg();
      return !done();
    }
    speed_ = profile(speed_, remaining, cfg_.vMax, cfg_.aMax, cfg_.vCreep, dt);
    v = leg.dir * speed_;
    // PI on the cross-track error (left of the heading positive) gives the heading setpoint.
    const double crossErr = cross(h, rel);
    integral_ = std::clamp(integral_ + crossErr * dt, -0.05, 0.05);
    const double lateral = cfg_.kCross * crossErr + cfg_.kiCross * integral_;
    const double headingErr = wrapAngle(p.phi - leg.heading);
    const double desired = -leg.dir * std::atan(lateral);
    w = std::clamp(cfg_.kHeading * (desired - headingErr), -cfg_.wMax, cfg_.wMax);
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
  const double reach = radius + lookahead + std::min(cfg_.vMax * cfg_.vMax / (2 * cfg_.aMax), remaining);
  return leg->dir > 0 ? Corridor{0, reach, radius} : Corridor{-reach, 0, radius};
}

}  // namespace labseq::platform
