// Where frames come from: a real V4L2 camera or the simulated one.
#pragma once

#include "devices/vision/frame.hpp"

namespace labseq::vision {

class Camera {
 public:
  virtual ~Camera() = default;
  // Takes the picture now, on the caller's thread: the next grab() delivers the scene as it was at
  // this call (LookWorker calls it when it hands a look over, grab() runs on its worker). A camera
  // that cannot be triggered ignores it; its next frame is the picture. Never blocks.
  virtual void expose() {}
  // Delivers the next frame; a clear error when the device is missing or the frame is bad.
  virtual Result<> grab(YuvFrame& out) = 0;
};

}  // namespace labseq::vision
