// centermodel as an action: image, match, correct, repeat until the displacement is within tolerance.
#pragma once

#include <functional>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "devices/common/action_status.hpp"
#include "devices/vision/engine.hpp"

namespace labseq::vision {

struct CenterOptions {
  double tolerance = 0.2e-3;                              // metres
  double angleTolerance = 0.1 * std::numbers::pi / 180;   // radians
  int maxTries = 6;                                       // images taken before giving up
};

class CenterModelAction {
 public:
  using Grab = std::function<Result<>(YuvFrame&)>;

  // Validates everything up front (device known, callback set, sane options); nothing moves on refusal.
  Result<> start(VisionEngine& engine, std::string_view device, Grab grab, CenterOptions options = {});
  // One image: Running means "apply correction() with an arm move, then step again";
  // Succeeded when the remaining displacement is within tolerance; Failed with message().
  ActionStatus step(double dt);
  void halt();

  const Eigen::Isometry3d& correction() const { return correction_; }  // tool frame, to apply now
  const Eigen::Isometry3d& total() const { return total_; }            // product of all corrections
  const Eigen::Isometry3d& remaining() const { return remaining_; }    // last measured displacement
  double lse() const { return lse_; }
  int tries() const { return tries_; }
  const std::string& message() const { return message_; }

 private:
  VisionEngine* engine_ = nullptr;
  std::string device_;
  Grab grab_;
  CenterOptions options_;
  YuvFrame frame_;
  Eigen::Isometry3d correction_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d total_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d remaining_ = Eigen::Isometry3d::Identity();
  double lse_ = 0.0;
  int tries_ = 0;
  bool active_ = false;
  std::string message_;
};

}  // namespace labseq::vision
