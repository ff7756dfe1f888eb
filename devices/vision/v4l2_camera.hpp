// Real camera through cv::VideoCapture (V4L2), converted to planar YUV 4:2:0.
#pragma once

#include <memory>
#include <string>

#include "devices/vision/camera.hpp"

namespace cv {
class VideoCapture;
}

namespace labseq::vision {

class V4l2Camera : public Camera {
 public:
  V4l2Camera();
  ~V4l2Camera() override;
  // Opens /dev/video<index> at width x height; an error names the device when it cannot be opened.
  Result<> open(int index, int width = 640, int height = 480);
  bool isOpen() const;
  Result<> grab(YuvFrame& out) override;

 private:
  std::unique_ptr<cv::VideoCapture> capture_;
  std::string device_;
};

}  // namespace labseq::vision
