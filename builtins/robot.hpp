#pragma once
// What the script commands drive: the robot and the lab, real or simulated. Each motion follows
// the action shape: a begin* call validates everything and starts it (or refuses: nothing moves),
// poll() advances the one running action and reports Running / Succeeded / Failed, halt() stops
// it in a controlled way. Only one action runs at a time, because a script is a sequence.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>

#include "devices/common/copy_text.hpp"
#include "runtime/vm/builtin.hpp"
#include "runtime/vm/bytecode.hpp"

namespace labseq::builtins {

using vm::ErrorText;

struct Displacement {  // what the vision engine saw, in the tool frame
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double lse = 0;      // least-squares error of the match (pixels)
};

// What the robot's own sensors tell about the lab, so that the host can re-establish attributes
// after a failure instead of guessing (docs/host.md). nullopt: this robot cannot tell.
struct Sensed {
  std::optional<std::string> gripperHolds;  // "" when the gripper is empty, else the kind held ("nunc")
  std::optional<bool> dockedAtCharger;
  std::optional<bool> armParked;            // folded into the park position, brakes on
};

// Something the operator must be told at once (an obstacle on the platform's path, and that it
// has gone), as fixed-size text: the robot raises it in the realtime loop.
struct Notice {
  std::array<char, 240> text{};  // NUL-terminated, cut at 239 bytes between characters
  void set(std::string_view s);
};

inline void Notice::set(std::string_view s) { copyText(s, text.data(), text.size()); }

class Robot {
 public:
  virtual ~Robot() = default;

  // Binds the robot to a program's devices (stations, frames, models) before anything runs.
  virtual bool bind(const vm::Program& program, std::string& why) {
    (void)program;
    (void)why;
    return true;
  }
  virtual Sensed sense() const { return {}; }
  // The next notice for the operator, if any (the host journals it and tells every front end).
  virtual bool nextNotice(Notice& out) {
    (void)out;
    return false;
  }
  // What the robot knows of the lab's inventory by sample tracking (which places hold which tubes,
  // what the gripper holds), as JSON; empty for a robot that keeps none. The host journals it at
  // open and whenever the revision (a count of its changes) moves.
  virtual std::string inventoryJson() const { return {}; }
  virtual uint64_t inventoryRevision() const { return 0; }

  // Arm
  virtual ActionStatus armStart(ErrorText& err) = 0;   // release the brakes
  virtual ActionStatus armStop(ErrorText& err) = 0;    // engage the brakes
  virtual ActionStatus beginApproach(const Eigen::Isometry3d& target, ErrorText& err) = 0;
  virtual ActionStatus beginRetreat(const Eigen::Isometry3d& from, ErrorText& err) = 0;
  virtual ActionStatus beginMove(const Eigen::Isometry3d& target, bool jointSpace, ErrorText& err) = 0;
  virtual ActionStatus beginCircle(const Eigen::Isometry3d& start, const Eigen::Isometry3d& via, const Eigen::Isometry3d& end, ErrorText& err) = 0;
  virtual ActionStatus beginForceMove(const Eigen::Isometry3d& target, const ForceSpec* ctrl, const ForceSpec* abort, ErrorText& err) = 0;
  virtual ActionStatus beginGripper(bool close, ErrorText& err) = 0;
  virtual ActionStatus pushSpeed(double scale, ErrorText& err) = 0;
  virtual ActionStatus popSpeed(ErrorText& err) = 0;
  virtual Eigen::Isometry3d toolPose() const = 0;

  // Vision: look once with the camera at the current tool pose. Succeeded with `out` filled, or
  // Running when the look runs off the caller's thread: poll() then finishes it and fills `out`
  // when it returns Succeeded, so `out` must stay valid until then (or until halt()).
  virtual ActionStatus lookForRegion(uint32_t color, Displacement& out, ErrorText& err) = 0;
  virtual ActionStatus lookForModel(uint32_t device, Displacement& out, ErrorText& err) = 0;
  virtual ActionStatus lookForSlot(uint32_t device, bool full, Displacement& out, ErrorText& err) = 0;
  virtual double centerTolerance() const = 0;  // metres; angles use centerToleranceAngle
  virtual double centerToleranceAngle() const = 0;
  virtual int centerMaxTries() const = 0;

  // Platform
  virtual ActionStatus beginDriveTo(uint32_t device, ErrorText& err) = 0;
  virtual ActionStatus beginDriveForward(double distance, ErrorText& err) = 0;

  // Lab extras
  virtual ActionStatus beginWait(double seconds, ErrorText& err) = 0;
  virtual ActionStatus beginReadBarcode(uint32_t device, ErrorText& err) = 0;
  virtual void message(std::string_view text) = 0;

  // The running action
  virtual ActionStatus poll(ErrorText& err) = 0;
  virtual void halt() = 0;
};

}  // namespace labseq::builtins
