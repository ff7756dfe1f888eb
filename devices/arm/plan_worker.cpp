#include "devices/arm/plan_worker.hpp"

namespace labseq::arm {

bool PlanWorker::submit(const PlanRequest& r) {
  if (busy()) return false;
  slot_.job().request = r;
  return slot_.submit();
}

// On the worker thread: the planner's refusals build their message here.
void PlanWorker::Job::run() {
  const PlanRequest& r = request;
  switch (r.kind) {
    case MotionKind::Move: result = planner->planMove(r.q, r.a, r.scale, motion); break;
    case MotionKind::MoveJ: result = planner->planMovej(r.q, r.a, r.scale, motion); break;
    case MotionKind::Circle: result = planner->planCircle(r.q, r.a, r.b, r.scale, motion); break;
    case MotionKind::FMove: result = planner->planFmove(r.q, r.force, r.a, r.scale, motion); break;
    case MotionKind::Approach: result = planner->planApproach(r.q, r.a, r.scale, motion); break;
    case MotionKind::Retreat: result = planner->planRetreat(r.q, r.a, r.scale, motion); break;
  }
}

}  // namespace labseq::arm
