#pragma once
// A Robot for the server tests: every motion takes `ticks` polls; a fault can be armed.
#include <atomic>
#include <string>

#include "builtins/robot.hpp"
#include "runtime/vm/vm.hpp"

namespace labseq::test {

using builtins::Displacement;
using vm::ErrorText;

class FakeRobot final : public builtins::Robot, public vm::Host {
 public:
  int ticks = 3;                    // polls per motion
  std::atomic<int> begun{0}, halts{0}, polls{0};
  std::atomic<bool> failNext{false};
  int left = 0;
  bool failing = false;

  ActionStatus begin() {
    ++begun;
    left = ticks;
    failing = failNext.exchange(false);
    return ActionStatus::Running;
  }
  ActionStatus armStart(ErrorText&) override { return ActionStatus::Succeeded; }
  ActionStatus armStop(ErrorText&) override { return ActionStatus::Succeeded; }
  ActionStatus beginApproach(const Eigen::Isometry3d&, ErrorText&) override { return begin(); }
  ActionStatus beginRetreat(const Eigen::Isometry3d&, ErrorText&) override { return begin(); }
  ActionStatus beginMove(const Eigen::Isometry3d&, bool, ErrorText&) override { return begin(); }
  ActionStatus beginCircle(const Eigen::Isometry3d&, const Eigen::Isometry3d&, const Eigen::Isometry3d&, ErrorText&) override { return begin(); }
  ActionStatus beginForceMove(const Eigen::Isometry3d&, const ForceSpec*, const ForceSpec*, ErrorText&) override { return begin(); }
  ActionStatus beginGripper(bool, ErrorText&) override { return begin(); }
  ActionStatus pushSpeed(double, ErrorText&) override { return ActionStatus::Succeeded; }
  ActionStatus popSpeed(ErrorText&) override { return ActionStatus::Succeeded; }
  Eigen::Isometry3d toolPose() const override { return Eigen::Isometry3d::Identity(); }
  ActionStatus lookForRegion(uint32_t, Displacement&, ErrorText&) override { return ActionStatus::Succeeded; }
  ActionStatus lookForModel(uint32_t, Displacement&, ErrorText&) override { return ActionStatus::Succeeded; }
  ActionStatus lookForSlot(uint32_t, bool, Displacement&, ErrorText&) override { return ActionStatus::Succeeded; }
  double centerTolerance() const override { return 1e-3; }
  double centerToleranceAngle() const override { return 1e-2; }
  int centerMaxTries() const override { return 3; }
  ActionStatus beginDriveTo(uint32_t, ErrorText&) override { return begin(); }
  ActionStatus beginDriveForward(double, ErrorText&) override { return begin(); }
  ActionStatus beginWait(double, ErrorText&) override { return begin(); }
  ActionStatus beginReadBarcode(uint32_t, ErrorText&) override { return begin(); }
  void message(std::string_view) override {}
  ActionStatus poll(ErrorText& err) override {
    ++polls;
    if (left <= 0) return ActionStatus::Succeeded;
    if (--left > 0) return ActionStatus::Running;
    if (failing) {
      err.set("simulated drive fault: CAN odometry timeout after 0.25 s");
      return ActionStatus::Failed;
    }
    return ActionStatus::Succeeded;
  }
  void halt() override {
    ++halts;
    left = 0;
  }
  Eigen::Isometry3d deviceFrame(uint32_t) override { return Eigen::Isometry3d::Identity(); }
};

}  // namespace labseq::test
