#pragma once
// Arm motion planning off the caller's thread: the planner validates a whole path (dense IK
// along it, some milliseconds), too long for a server's 10 ms loop tick. One plan at a time in
// one preallocated slot (devices/common/worker_slot.hpp); the ArmController hands requests over
// (request*) and collects the Motion (pollPlan).
#include "devices/arm/motion.hpp"
#include "devices/arm/planner.hpp"
#include "devices/common/action_status.hpp"
#include "devices/common/result.hpp"
#include "devices/common/worker_slot.hpp"

namespace labseq::arm {

// What to plan: a script motion from configuration q at speed scale `scale`. `a` is the target
// (for a circle: the via pose, `b` its end); `force` only for FMove.
struct PlanRequest {
  MotionKind kind = MotionKind::Move;
  Joints q = Joints::Zero();
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = Eigen::Isometry3d::Identity();
  ForceSpec force{};
  double scale = 1.0;
};

class PlanWorker {
 public:
  explicit PlanWorker(const Planner& planner) { slot_.job().planner = &planner; }

  // Hands one plan to the worker; false (nothing happens) while a plan is still in flight.
  bool submit(const PlanRequest& r);
  bool busy() const { return !slot_.free(); }
  // Running while the worker plans; Succeeded: result() and motion() are ready until the next
  // submit; Idle: nothing asked, or cancelled.
  ActionStatus poll() const { return slot_.poll(); }
  const Result<>& result() const { return slot_.job().result; }
  const Motion& motion() const { return slot_.job().motion; }
  const PlanRequest& request() const { return slot_.job().request; }
  void cancel() { slot_.cancel(); }
  // Blocks until no plan is in flight (the dry run's loop; never a realtime thread).
  void wait() const { slot_.wait(); }

 private:
  struct Job {
    const Planner* planner = nullptr;
    PlanRequest request;
    Result<> result;
    Motion motion;
    void run();
  };
  WorkerSlot<Job> slot_;
};

}  // namespace labseq::arm
