#include "runtime/guarded_robot.hpp"

namespace labseq {

ActionStatus GuardedRobot::pushSpeed(double scale, ErrorText& err) {
  ActionStatus s = inner_.pushSpeed(scale, err);
  if (s != ActionStatus::Failed) ++pushed_;
  return s;
}

ActionStatus GuardedRobot::popSpeed(ErrorText& err) {
  ActionStatus s = inner_.popSpeed(err);
  if (s != ActionStatus::Failed && pushed_ > 0) --pushed_;
  return s;
}

void GuardedRobot::unwindSpeed() {
  ErrorText ignored;
  for (; pushed_ > 0; --pushed_) (void)inner_.popSpeed(ignored);
}

void GuardedRobot::message(std::string_view text) {
  inner_.message(text);
  Message m;
  m.text.set(text);
  m.placed = where_ && where_(user_, m.function, m.line);
  (void)messages_.push(m);  // a burst of more than 64 messages in one statement keeps the first 64
}

}  // namespace labseq
