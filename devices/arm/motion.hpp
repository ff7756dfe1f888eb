#pragma once
// A validated motion: what the planner produces and the controller executes. Plain data of fixed
// size, so it can be copied through the lock-free command queue into the realtime thread.
#include "devices/common/force_spec.hpp"
#include "devices/arm/path.hpp"

#include <array>

namespace labseq::arm {

enum class MotionKind : uint8_t { Move, MoveJ, Circle, FMove, Approach, Retreat };

const char* to_string(MotionKind k);

// Closest approach to a limit over the whole path (the paper's Fig. 13 safety margin).
struct PlanMargin {
  double jointMargin = 0;        // rad, smallest distance of any joint to its limit
  int joint = 0;                  // 1-based joint number where that happens
  double jointAt = 0;            // fraction of the whole motion (0..1) where that happens
  double minManipulability = 0;  // smallest sqrt(det(J J^T)) along the Cartesian parts
  double speedRatio = 0;         // largest |qd_i| / qd_max_i along the motion (<= 1)
};

struct Motion {
  static constexpr int kMaxSegments = 3;
  MotionKind kind = MotionKind::Move;
  std::array<Segment, kMaxSegments> seg{};
  int count = 0;
  bool hasForce = false;
  ForceSpec force{};
  PlanMargin margin{};
  Joints qStart = Joints::Zero();  // the configuration the plan starts from
  Joints qGoal = Joints::Zero();   // as validated
  Eigen::Isometry3d xGoal = Eigen::Isometry3d::Identity();
  double duration() const;          // s, sum of the segment profiles
};

}  // namespace labseq::arm
