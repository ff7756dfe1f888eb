#pragma once
// Inverse kinematics for the 7-DOF S-R-S arm, seeded from the current configuration.
//
// 1. Damped least squares (Levenberg-Marquardt with Sugihara's error-dependent damping) from
//    the seed, joints clamped to their limits every iteration, plus null-space motion that
//    pushes joints away from their limits (the redundancy is used, not ignored).
// 2. If that stalls (clamped against a limit, or too far from the seed), a deterministic
//    fallback uses the closed form of the S-R-S geometry: for each elbow / shoulder / wrist
//    branch and for swivel (arm) angles stepping outwards from the seed's, it builds the exact
//    solution and keeps the in-limit one closest to the seed, polished by the same DLS.
// No heap allocation; all matrices are fixed size.
#include "devices/arm/kinematics.hpp"

namespace labseq::arm {

struct IkOptions {
  double posTol = 1e-6;          // m
  double rotTol = 1e-6;          // rad
  int maxIterations = 40;        // per DLS attempt
  double nullGain = 0.1;         // null-space joint-limit avoidance gain
  double limitZone = 0.85;       // avoidance acts beyond this fraction of the half range
  int swivelSteps = 36;          // fallback grid over the swivel angle (360 deg / steps)
};

struct IkResult {
  bool ok = false;
  int iterations = 0;      // DLS iterations in total
  bool usedFallback = false;
  double posErr = 0;      // m
  double rotErr = 0;      // rad
};

class IkSolver {
 public:
  explicit IkSolver(const ArmModel& m, IkOptions o = {});
  // q_out is always inside the joint limits; ok says whether the pose was reached within tolerance.
  IkResult solve(const Eigen::Isometry3d& target, const Joints& seed, Joints& qOut) const;
  // The configuration for `target` with the best joint scope: largest distance to the nearest
  // joint limit (relative to each joint's range) over all branches and swivel angles, among the
  // non-singular ones. Used to unfold the arm for `approach`. False if none exists.
  bool solveBestScope(const Eigen::Isometry3d& target, const Joints& seed, Joints& qOut) const;
  const ArmModel& model() const { return model_; }

 private:
  bool dls(const Eigen::Isometry3d& target, Joints& q, IkResult& r) const;
  bool closedForm(const Eigen::Isometry3d& target, const Joints& seed, bool bestScope,
                   Joints& q) const;
  ArmModel model_;
  IkOptions opt_;
};

}  // namespace labseq::arm
