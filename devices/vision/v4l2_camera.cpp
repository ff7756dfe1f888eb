#include "devices/vision/v4l2_camera.hpp"

#include <opencv2/videoio.hpp>

namespace labseq::vision {

V4l2Camera::V4l2Camera() : capture_(std::make_unique<cv::VideoCapture>()) {}
V4l2Camera::~V4l2Camera() = default;

Result<> V4l2Camera::open(int index, int width, int height) {
  device_ = "/dev/video" + std::to_string(index);
  if (!capture_->open(index, cv::CAP_V4L2)) {
    return Error{ErrorCode::Io, "cannot open camera " + device_ + " (no such device or no permission)"};
  }
  capture_->set(cv::CAP_PROP_FRAME_WIDTH, width);
  capture_->set(cv::CAP_PROP_FRAME_HEIGHT, height);
  return {};
}

bool V4l2Camera::isOpen() const { return capture_->isOpened(); }

Result<> V4l2Camera::grab(YuvFrame& out) {
  if (!capture_->isOpened()) {
    return Error{ErrorCode::Io, "camera " + (device_.empty() ? std::string("(none)") : device_) + " is not open"};
  }
  cv::Mat bgr;
  if (!capture_->read(bgr) || bgr.empty()) {
    return Error{ErrorCode::Fault, "camera " + device_ + " delivered no frame"};
  }
  return fromBgr(bgr, out);
}

}  // namespace labseq::vision
