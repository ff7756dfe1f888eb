// Where frames come from: a real V4L2 camera or the simulated one.
#pragma once

#include "devices/vision/frame.hpp"

namespace labseq::vision {

class Camera {
 public:
  virtual ~Camera() = default;
  // Delivers the next frame; a clear error when the device is missing or the frame is bad.
  virtual Result<> grab(YuvFrame& out) = 0;
};

}  // namespace labseq::vision
