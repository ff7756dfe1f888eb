// Motion execution (paper section III-C): each path segment is a line followed with a PI
// controller on cross-track error and a 1-D trapezoidal speed profile; turns happen in place with
// their own trapezoidal profile. A leg ends when the platform crosses the line perpendicular to
// the segment through its target (or the target heading): no catch-radius hunting.
#pragma once

#include "devices/platform/geometry.hpp"
#include "devices/platform/corridor.hpp"

#include <vector>

namespace labseq::platform {

struct MotionConfig {
  double vMax = 0.5;        // m/s
  double aMax = 0.5;        // m/s^2, both accelerating and braking
  double vCreep = 0.01;     // m/s, least speed until the stop line is crossed
  double wMax = 1.0;        // rad/s
  double alphaMax = 1.5;    // rad/s^2
  double wCreep = 0.02;     // rad/s
  double kCross = 3.0;      // 1/m: cross-track error to heading correction (proportional)
  double kiCross = 1.0;     // 1/(m s): integral part
  double kHeading = 6.0;    // 1/s: heading error to turn rate
  double headingTolerance = 2e-4;  // rad: a turn this small is already done
};

class MotionExecutor {
 public:
  struct Leg {
    enum Kind { Turn, Drive } kind;
    Vec2 a, b;       // Drive: from a to b
    double heading;  // Turn: target; Drive: platform heading along the line
    int dir;         // Drive: +1 forwards, -1 backwards
  };

  explicit MotionExecutor(MotionConfig config = {}) : cfg_(config) {}
  void clear();
  void reserve(size_t legs) { legs_.reserve(legs); }
  void addTurn(double heading) { legs_.push_back({Leg::Turn, {}, {}, heading, 0}); }
  void addDrive(const Vec2& a, const Vec2& b, double heading, int dir) { legs_.push_back({Leg::Drive, a, b, heading, dir}); }

  // One control period: the forward speed v and turn rate w to command. Returns false once the
  // last leg is done (then v = w = 0).
  bool step(const Pose2& estimate, double dt, double& v, double& w);
  // While paused the command is zero; on resume the current leg's profile restarts from rest.
  void pause();
  bool done() const { return leg_ >= legs_.size(); }
  const Leg* current() const { return done() ? nullptr : &legs_[leg_]; }
  // Area in the platform frame that must be free for the current leg, with a braking margin.
  Corridor corridor(const Pose2& estimate, double radius, double lookahead) const;
  const MotionConfig& config() const { return cfg_; }

 private:
  void nextLeg();

  MotionConfig cfg_;
  std::vector<Leg> legs_;
  size_t leg_ = 0;
  bool legStarted_ = false;
  double speed_ = 0;      // commanded |v| or |w| of the profile
  double integral_ = 0;   // of the cross-track error
  int turnSign_ = 0;
};

}  // namespace labseq::platform
