#pragma once
// Turns a script motion into a validated Motion. Every motion is checked BEFORE it starts along
// its whole path, sampled densely, for reach, joint limits, joint speed limits and singularities;
// a refusal names the limit, the value and where on the path it would happen. Not realtime
// (builds error strings), allocation-free otherwise.
#include "arm/ik.hpp"
#include "arm/motion.hpp"

namespace labseq::arm {

struct PlannerConfig {
  double sample_step_m = 0.001;    // Cartesian path sampling: at most 1 mm ...
  double sample_step_rad = 0.005;  // ... and 0.3 deg between samples
  int min_samples = 50;
  int max_samples = 20000;
  double fmove_lin_speed = 0.02;   // m/s at speed scale 1: force-guarded motions are slow
  double fmove_max_yield = 0.05;   // m a force-controlled axis may yield beyond the line
  double park_tolerance = 0.05;    // rad: approach must start this close to the park pose
};

class Planner {
 public:
  explicit Planner(const ArmModel& m, PlannerConfig c = {});

  // All take the configuration the motion starts from, the target TCP pose in the base frame
  // and the current speed scale (SpeedStack::scale()).
  Status plan_move(const Joints& q, const Eigen::Isometry3d& target, double scale, Motion& out) const;
  Status plan_movej(const Joints& q, const Eigen::Isometry3d& target, double scale, Motion& out) const;
  Status plan_movej(const Joints& q, const Joints& goal, double scale, Motion& out) const;
  Status plan_circle(const Joints& q, const Eigen::Isometry3d& via, const Eigen::Isometry3d& end,
                     double scale, Motion& out) const;
  Status plan_fmove(const Joints& q, const ForceSpec& f, const Eigen::Isometry3d& target,
                    double scale, Motion& out) const;
  // Park -> turn S1 towards the target -> best-joint-scope configuration at target.
  Status plan_approach(const Joints& q, const Eigen::Isometry3d& target, double scale, Motion& out) const;
  // Straight line to target, then the approach's joint moves in reverse order into park.
  Status plan_retreat(const Joints& q, const Eigen::Isometry3d& target, double scale, Motion& out) const;

  const ArmModel& model() const { return model_; }
  const IkSolver& ik() const { return ik_; }
  const PlannerConfig& config() const { return cfg_; }

 private:
  Status time_segment(Segment& s, double scale, double lin_speed) const;
  // Walks a Cartesian segment with the same pseudo-inverse law the controller tracks it with;
  // q enters as the start configuration and leaves as the end one.
  Status check_cartesian(Segment& s, Joints& q, double t_before, double t_total, PlanMargin& m) const;
  Status check_joint(const Segment& s, double t_before, double t_total, PlanMargin& m) const;
  Status finish(Motion& out, double scale) const;
  ArmModel model_;
  IkSolver ik_;
  PlannerConfig cfg_;
};

}  // namespace labseq::arm
