#pragma once
// The robot as the host lets the VM drive it. Every call goes through to the real (or simulated)
// robot; on the way the host learns what its policy needs (docs/host.md):
//   - the speed levels the invocation pushed (unwound when it fails or is aborted),
//   - a drive of the platform (what the robot measured where it stood lapses),
//   - the scripts' messages for the operator (journaled by the host after the poll), each with
//     the function and line that said it, taken when it is said: by the time the host journals
//     it the VM may have left that function (a `message` that is its last statement).
// It allocates nothing: the message queue is a fixed ring of fixed-size texts.
#include <array>
#include <cstdint>

#include "builtins/robot.hpp"
#include "devices/common/spsc_ring.hpp"

namespace labseq {

using vm::ErrorText;

class GuardedRobot final : public builtins::Robot {
 public:
  using DriveHook = void (*)(void* user);
  // Where the script is now: false outside a function.
  using WhereHook = bool (*)(void* user, uint32_t& function, uint32_t& line);
  struct Message {
    builtins::Notice text;
    bool placed = false;  // function and line are known
    uint32_t function = 0, line = 0;
  };
  GuardedRobot(builtins::Robot& inner, DriveHook onDrive, WhereHook where, void* user)
      : inner_(inner), onDrive_(onDrive), where_(where), user_(user) {}

  void beginInvocation() { pushed_ = 0; }
  // Pops what the invocation pushed and did not pop (a failure skipped its popspeed).
  void unwindSpeed();
  bool popMessage(Message& out) { return messages_.pop(out); }
  builtins::Robot& inner() { return inner_; }

  // builtins::Robot
  bool bind(const vm::Program& program, std::string& why) override { return inner_.bind(program, why); }
  builtins::Sensed sense() const override { return inner_.sense(); }
  bool nextNotice(builtins::Notice& out) override { return inner_.nextNotice(out); }
  std::string inventoryJson() const override { return inner_.inventoryJson(); }
  uint64_t inventoryRevision() const override { return inner_.inventoryRevision(); }
  ActionStatus armStart(ErrorText& err) override { return inner_.armStart(err); }
  ActionStatus armStop(ErrorText& err) override { return inner_.armStop(err); }
  ActionStatus beginApproach(const Eigen::Isometry3d& target, ErrorText& err) override { return inner_.beginApproach(target, err); }
  ActionStatus beginRetreat(const Eigen::Isometry3d& from, ErrorText& err) override { return inner_.beginRetreat(from, err); }
  ActionStatus beginMove(const Eigen::Isometry3d& target, bool jointSpace, ErrorText& err) override {
    return inner_.beginMove(target, jointSpace, err);
  }
  ActionStatus beginCircle(const Eigen::Isometry3d& start, const Eigen::Isometry3d& via, const Eigen::Isometry3d& end,
                           ErrorText& err) override {
    return inner_.beginCircle(start, via, end, err);
  }
  ActionStatus beginForceMove(const Eigen::Isometry3d& target, const ForceSpec* ctrl, const ForceSpec* abort, ErrorText& err) override {
    return inner_.beginForceMove(target, ctrl, abort, err);
  }
  ActionStatus beginGripper(bool close, ErrorText& err) override { return inner_.beginGripper(close, err); }
  ActionStatus pushSpeed(double scale, ErrorText& err) override;
  ActionStatus popSpeed(ErrorText& err) override;
  Eigen::Isometry3d toolPose() const override { return inner_.toolPose(); }
  ActionStatus lookForRegion(uint32_t color, builtins::Displacement& out, ErrorText& err) override {
    return inner_.lookForRegion(color, out, err);
  }
  ActionStatus lookForModel(uint32_t device, builtins::Displacement& out, ErrorText& err) override {
    return inner_.lookForModel(device, out, err);
  }
  ActionStatus lookForSlot(uint32_t device, bool full, builtins::Displacement& out, ErrorText& err) override {
    return inner_.lookForSlot(device, full, out, err);
  }
  double centerTolerance() const override { return inner_.centerTolerance(); }
  double centerToleranceAngle() const override { return inner_.centerToleranceAngle(); }
  int centerMaxTries() const override { return inner_.centerMaxTries(); }
  ActionStatus beginDriveTo(uint32_t device, ErrorText& err) override { return drive(inner_.beginDriveTo(device, err)); }
  ActionStatus beginDriveForward(double distance, ErrorText& err) override { return drive(inner_.beginDriveForward(distance, err)); }
  ActionStatus beginWait(double seconds, ErrorText& err) override { return inner_.beginWait(seconds, err); }
  ActionStatus beginReadBarcode(uint32_t device, ErrorText& err) override { return inner_.beginReadBarcode(device, err); }
  void message(std::string_view text) override;
  ActionStatus poll(ErrorText& err) override { return inner_.poll(err); }
  void halt() override { inner_.halt(); }

 private:
  ActionStatus drive(ActionStatus s) {
    // The platform leaves the spot where the measurements were made (even a drive that fails moved).
    if (s != ActionStatus::Failed && onDrive_) onDrive_(user_);
    return s;
  }

  builtins::Robot& inner_;
  DriveHook onDrive_;
  WhereHook where_;
  void* user_;
  int pushed_ = 0;
  SpscRing<Message, 64> messages_;
};

}  // namespace labseq
