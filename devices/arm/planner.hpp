#pragma once
// Turns a script motion into a validated Motion. Every motion is checked BEFORE it starts along
// its whole path, sampled densely, for reach, joint limits, joint speed limits and singularities;
// a refusal names the limit, the value and where on the path it would happen. Not realtime
// (builds error strings), allocation-free otherwise.
#include "devices/arm/ik.hpp"
#include "devices/arm/motion.hpp"
#include "devices/common/result.hpp"

namespace labseq::arm {

struct PlannerConfig {
  double sampleStepM = 0.001;    // Cartesian path sampling: at most 1 mm ...
  double sampleStepRad = 0.005;  // ... and 0.3 deg between samples
  int minSamples = 50;
  int maxSamples = 20000;
  double fmoveLinSpeed = 0.02;   // m/s at speed scale 1: force-guarded motions are slow
  double fmoveMaxYield = 0.05;   // m a force-controlled axis may yield beyond the line
  double parkTolerance = 0.05;    // rad: approach must start this close to the park pose
};

class Planner {
 public:
  explicit Planner(const ArmModel& m, PlannerConfig c = {});

  // All take the configuration the motion starts from, the target TCP pose in the base frame
  // and the current speed scale (SpeedStack::scale()).
  Result<> planMove(const Joints& q, const Eigen::Isometry3d& target, double scale, Motion& out) const;
  Result<> planMovej(const Joints& q, const Eigen::Isometry3d& target, double scale, Motion& out) const;
  Result<> planMovej(const Joints& q, const Joints& goal, double scale, Motion& out) const;
  Result<> planCircle(const Joints& q, const Eigen::Isometry3d& via, const Eigen::Isometry3d& end,
                       double scale, Motion& out) const;
  Result<> planFmove(const Joints& q, const ForceSpec& f, const Eigen::Isometry3d& target,
                      double scale, Motion& out) const;
  // Park -> turn S1 towards the target -> best-joint-scope configuration at target.
  Result<> planApproach(const Joints& q, const Eigen::Isometry3d& target, double scale, Motion& out) const;
  // Straight line to target, then the approach's joint moves in reverse order into park.
  Result<> planRetreat(const Joints& q, const Eigen::Isometry3d& target, double scale, Motion& out) const;

  const ArmModel& model() const { return model_; }
  const IkSolver& ik() const { return ik_; }
  const PlannerConfig& config() const { return cfg_; }

 private:
  Result<> timeSegment(Segment& s, double scale, double linSpeed) const;
  // Walks a Cartesian segment with the same pseudo-inverse law the controller tracks it with;
  // q enters as the start configuration and leaves as the end one.
  Result<> checkCartesian(Segment& s, Joints& q, double tBefore, double tTotal, PlanMargin& m) const;
  Result<> checkJoint(const Segment& s, double tBefore, double tTotal, PlanMargin& m) const;
  Result<> finish(Motion& out, double scale) const;
  ArmModel model_;
  IkSolver ik_;
  PlannerConfig cfg_;
};

}  // namespace labseq::arm
