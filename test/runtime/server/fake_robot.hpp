#pragma once
// A Robot for the server tests: every motion takes `ticks` polls; a fault can be armed.
#include <atomic>
#include <string>

#include "builtins/robot.hpp"
#include "runtime/vm/vm.hpp"

namespace labseq::test {

using builtins::Displacement;
using vm::ErrorText;
using vm::Status;

class FakeRobot final : public builtins::Robot, public vm::Host {
 public:
  int ticks = 3;                    // polls per motion
  std::atomic<int> begun{0}, halts{0}, polls{0};
  std::atomic<bool> failNext{false};
  int left = 0;
  bool failing = false;

  Status begin() {
    ++begun;
    left = ticks;
    failing = failNext.exchange(false);
    return Status::Running;
  }
  Status armStart(ErrorText&) override { return Status::Done; }
  Status armStop(ErrorText&) override { return Status::Done; }
  Status beginApproach(const Eigen::Isometry3d&, ErrorText&) override { return begin(); }
  Status beginRetreat(const Eigen::Isometry3d&, ErrorText&) override { return begin(); }
  Status beginMove(const Eigen::Isometry3d&, bool, ErrorText&) override { return begin(); }
  Status beginCircle(const Eigen::Isometry3d&, const Eigen::Isometry3d&, const Eigen::Isometry3d&, ErrorText&) override { return begin(); }
  Status beginForceMove(const Eigen::Isometry3d&, const ForceSpec*, const ForceSpec*, ErrorText&) override { return begin(); }
  Status beginGripper(bool, ErrorText&) override { return begin(); }
  Status pushSpeed(double, ErrorText&) override { return Status::Done; }
  Status popSpeed(ErrorText&) override { return Status::Done; }
  Eigen::Isometry3d toolPose() const override { return Eigen::Isometry3d::Identity(); }
  Status lookForRegion(uint32_t, Displacement&, ErrorText&) override { return Status::Done; }
  Status lookForModel(uint32_t, Displacement&, ErrorText&) override { return Status::Done; }
  Status lookForSlot(uint32_t, bool, Displacement&, ErrorText&) override { return Status::Done; }
  double centerTolerance() const override { return 1e-3; }
  double centerToleranceAngle() const override { return 1e-2; }
  int centerMaxTries() const override { return 3; }
  Status beginDriveTo(uint32_t, ErrorText&) override { return begin(); }
  Status beginDriveForward(double, ErrorText&) override { return begin(); }
  Status beginWait(double, ErrorText&) override { return begin(); }
  Status beginReadBarcode(uint32_t, ErrorText&) override { return begin(); }
  void message(std::string_view) override {}
  Status poll(ErrorText& err) override {
    ++polls;
    if (left <= 0) return Status::Done;
    if (--left > 0) return Status::Running;
    if (failing) {
      err.set("simulated drive fault: CAN odometry timeout after 0.25 s");
      return Status::Failed;
    }
    return Status::Done;
  }
  void halt() override {
    ++halts;
    left = 0;
  }
  Eigen::Isometry3d deviceFrame(uint32_t) override { return Eigen::Isometry3d::Identity(); }
};

}  // namespace labseq::test
