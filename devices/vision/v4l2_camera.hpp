// The real camera at the tool: a Video4Linux2 capture device (/dev/videoN) streaming YUYV 4:2:2
// through memory-mapped buffers (the V4L2 API, "Streaming I/O (Memory Mapping)"). The vision
// engine works in YUV, so a frame is the camera's own luma and its chroma averaged over each two
// rows into 4:2:0: no colour conversion on the way. The device streams all the time; a grab after
// expose() skips the frames captured before it, so a look never sees the scene before the arm
// arrived. A camera that fails (unplugged, a driver error, a stalled stream) fails that grab with
// the kernel's words and is closed; the next grab opens it again, so the camera plugged back in
// serves the next look. Another camera found at the device is refused.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "devices/vision/camera.hpp"

namespace labseq::vision {

// YUYV 4:2:2 (Y0 U Y1 V per two pixels, bytesPerLine per row) into a 4:2:0 frame: luma as is,
// each chroma sample the mean of the two rows it covers. width and height must be even.
Result<> fromYuyv(const uint8_t* data, int width, int height, std::size_t bytesPerLine, YuvFrame& out);

class V4l2Camera : public Camera {
 public:
  V4l2Camera() = default;
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  // Opens the device (/dev/videoN, or a stable name under /dev/v4l/by-id) and starts streaming progressive YUYV at exactly width x height
  // (the vision's camera model is calibrated for it); an error names the device and why when it
  // cannot. The device is kept: grab() opens it again after a failure.
  Result<> open(const std::string& device, int width = 640, int height = 480);
  bool isOpen() const { return fd_ >= 0; }
  void expose() override;  // the next grab delivers a frame captured after this call
  // The next frame (after expose(): the first one captured after it), waiting at most one second.
  // A closed camera that was opened before is opened again first.
  Result<> grab(YuvFrame& out) override;

 private:
  Result<> fail(const std::string& what);  // closes, with errno's words
  Result<> start();                          // opens device_ and streams at width_ x height_
  Result<> capture(YuvFrame& out);           // one grab on an open device
  void close();

  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };
  int fd_ = -1;
  std::string device_;
  std::string identity_;  // the card and bus of the first open: a reopen must find the same camera
  std::vector<Buffer> buffers_;
  std::atomic<int64_t> exposedAt_{0};  // ns on CLOCK_MONOTONIC, the buffers' clock; 0: any frame
  int width_ = 0, height_ = 0;
  std::size_t bytesPerLine_ = 0;
};

}  // namespace labseq::vision
