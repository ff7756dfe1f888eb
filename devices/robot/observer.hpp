#pragma once
// What the robot does, told as it does it (docs/robot.md, "The simulated lab"). Nothing flows
// back: the robot learns what happened only through its backends. The simulated lab's physics
// listens here for the moments it evaluates discretely (a lid hooked at the start of a move, a
// button pressed or a tube let go at the end of one); a real lab needs none of it.
#include <Eigen/Geometry>
#include <string_view>

#include "devices/platform/planner.hpp"

namespace labseq::robot {

struct ArmMotionStart {
  std::string_view kind;  // "approach", "retreat", "move", "movej", "circle", "fmove", "open", "close"
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();  // where the tool goes (circle: the arc's end)
  bool guarded = false;   // fmove: force-guarded (an abort condition only, no force control)
  int station = -1;       // the device the platform stands at, -1 elsewhere
};

class Observer {
 public:
  virtual ~Observer() = default;
  virtual void armMotionBegins(const ArmMotionStart& motion) { (void)motion; }
  virtual void armMotionEnded(bool ok) { (void)ok; }  // also when halted (ok false)
  // target: the device driven to, -1 for `mobile forward`; path: the planned path.
  virtual void driveBegins(int target, const platform::Path& path) { (void)target; (void)path; }
  virtual void driveEnded(bool ok) { (void)ok; }
  virtual void lookBegins(bool model) { (void)model; }  // before the camera exposes
  // The barcode scanner answered a read (not the code: the robot turns the tube, or gives up).
  virtual void barcodeMissed(bool givingUp) { (void)givingUp; }
};

}  // namespace labseq::robot
