#include "devices/vision/center_model.hpp"

#include <cmath>

namespace labseq::vision {

namespace {
double angleOf(const Eigen::Isometry3d& t) { return Eigen::AngleAxisd(t.linear()).angle(); }
}  // namespace

Result<> CenterModelAction::start(VisionEngine& engine, std::string_view device, Grab grab, CenterOptions options) {
  active_ = false;
  if (engine.matcher().find(device) < 0) {
    return Error{ErrorCode::Invalid, "centermodel: no model for device '" + std::string(device) + "'"};
  }
  if (!grab) {
    return Error{ErrorCode::Invalid, "centermodel " + std::string(device) + ": no camera"};
  }
  if (!(options.tolerance > 0.0) || !(options.angleTolerance > 0.0) || options.maxTries < 1) {
    return Error{ErrorCode::Invalid, "centermodel " + std::string(device) + ": tolerances must be > 0 and at least one try allowed"};
  }
  engine_ = &engine;
  device_ = std::string(device);
  grab_ = std::move(grab);
  options_ = options;
  correction_ = total_ = remaining_ = Eigen::Isometry3d::Identity();
  lse_ = 0.0;
  tries_ = 0;
  message_.clear();
  active_ = true;
  return {};
}

ActionStatus CenterModelAction::step(double /*dt: one image per step, the arm move happens in between*/) {
  if (!active_) {
    return ActionStatus::Failed;
  }
  correction_ = Eigen::Isometry3d::Identity();
  ++tries_;
  if (Result<> s = grab_(frame_); !s) {
    active_ = false;
    message_ = "centermodel " + device_ + ": " + s.error().message;
    return ActionStatus::Failed;
  }
  Result<Confirmation> c = engine_->confirmModel(frame_, device_);
  if (!c) {
    active_ = false;
    message_ = "centermodel " + device_ + " (image " + std::to_string(tries_) + "): " + c.error().message;
    return ActionStatus::Failed;
  }
  remaining_ = c->displacement;
  lse_ = c->lse;
  const double dist = remaining_.translation().norm();
  const double ang = angleOf(remaining_);
  if (dist <= options_.tolerance && ang <= options_.angleTolerance) {
    active_ = false;
    return ActionStatus::Succeeded;
  }
  if (tries_ >= options_.maxTries) {
    active_ = false;
    message_ = "centermodel " + device_ + ": not within " + formatLength(options_.tolerance) + " / " +
               formatAngle(options_.angleTolerance) + " after " + std::to_string(tries_) + " images: remaining " +
               formatLength(dist) + ", " + formatAngle(ang) + ", LSE " + formatPixels(lse_);
    return ActionStatus::Failed;
  }
  correction_ = remaining_;
  total_ = total_ * correction_;
  return ActionStatus::Running;
}

void CenterModelAction::halt() {
  if (active_) {
    message_ = "centermodel " + device_ + ": halted after " + std::to_string(tries_) + " image(s)";
  }
  active_ = false;
  correction_ = Eigen::Isometry3d::Identity();
}

}  // namespace labseq::vision
