#pragma once
// What the script commands drive: the robot and the lab, real or simulated. Each motion follows
// the action shape: a begin* call validates everything and starts it (or refuses: nothing moves),
// poll() advances the one running action and reports Running / Done / Failed, halt() stops it in
// a controlled way. Only one action runs at a time, because a script is a sequence.
#include <Eigen/Geometry>
#include <string_view>

#include "runtime/vm/builtin.hpp"

namespace labseq::builtins {

using vm::ErrorText;
using vm::Status;

struct Displacement {  // what the vision engine saw, in the tool frame
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double lse = 0;      // least-squares error of the match (pixels)
};

class Robot {
 public:
  virtual ~Robot() = default;

  // Arm
  virtual Status armStart(ErrorText& err) = 0;   // release the brakes
  virtual Status armStop(ErrorText& err) = 0;    // engage the brakes
  virtual Status beginApproach(const Eigen::Isometry3d& target, ErrorText& err) = 0;
  virtual Status beginRetreat(const Eigen::Isometry3d& from, ErrorText& err) = 0;
  virtual Status beginMove(const Eigen::Isometry3d& target, bool jointSpace, ErrorText& err) = 0;
  virtual Status beginCircle(const Eigen::Isometry3d& start, const Eigen::Isometry3d& via, const Eigen::Isometry3d& end, ErrorText& err) = 0;
  virtual Status beginForceMove(const Eigen::Isometry3d& target, const ForceSpec* ctrl, const ForceSpec* abort, ErrorText& err) = 0;
  virtual Status beginGripper(bool close, ErrorText& err) = 0;
  virtual Status pushSpeed(double scale, ErrorText& err) = 0;
  virtual Status popSpeed(ErrorText& err) = 0;
  virtual Eigen::Isometry3d toolPose() const = 0;

  // Vision: look once with the camera at the current tool pose.
  virtual Status lookForRegion(uint32_t color, Displacement& out, ErrorText& err) = 0;
  virtual Status lookForModel(uint32_t device, Displacement& out, ErrorText& err) = 0;
  virtual Status lookForSlot(uint32_t device, bool full, Displacement& out, ErrorText& err) = 0;
  virtual double centerTolerance() const = 0;  // metres; angles use centerToleranceAngle
  virtual double centerToleranceAngle() const = 0;
  virtual int centerMaxTries() const = 0;

  // Platform
  virtual Status beginDriveTo(uint32_t device, ErrorText& err) = 0;
  virtual Status beginDriveForward(double distance, ErrorText& err) = 0;

  // Lab extras
  virtual Status beginWait(double seconds, ErrorText& err) = 0;
  virtual Status beginReadBarcode(uint32_t device, ErrorText& err) = 0;
  virtual void message(std::string_view text) = 0;

  // The running action
  virtual Status poll(ErrorText& err) = 0;
  virtual void halt() = 0;
};

}  // namespace labseq::builtins
