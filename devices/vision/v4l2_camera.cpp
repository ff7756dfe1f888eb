#include "devices/vision/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>

namespace labseq::vision {

namespace {

// ioctl, again when a signal interrupted it.
int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do r = ::ioctl(fd, request, arg);
  while (r < 0 && errno == EINTR);
  return r;
}

std::string fourcc(uint32_t f) {
  return {static_cast<char>(f & 0xFF), static_cast<char>((f >> 8) & 0xFF), static_cast<char>((f >> 16) & 0xFF), static_cast<char>((f >> 24) & 0xFF)};
}

}  // namespace

Result<> fromYuyv(const uint8_t* data, int width, int height, std::size_t bytesPerLine, YuvFrame& out) {
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0 || bytesPerLine < static_cast<std::size_t>(width) * 2)
    return Error{ErrorCode::Invalid, "a YUYV frame of " + std::to_string(width) + " x " + std::to_string(height) + " (" + std::to_string(bytesPerLine) +
                                         " bytes per line): the size must be even and a line 2 bytes per pixel"};
  out.create(width, height);
  for (int r = 0; r < height; r += 2) {
    const uint8_t* a = data + static_cast<std::size_t>(r) * bytesPerLine;
    const uint8_t* b = a + bytesPerLine;
    uint8_t* ya = out.y.ptr<uint8_t>(r);
    uint8_t* yb = out.y.ptr<uint8_t>(r + 1);
    uint8_t* u = out.u.ptr<uint8_t>(r / 2);
    uint8_t* v = out.v.ptr<uint8_t>(r / 2);
    for (int c = 0; c < width; c += 2) {
      const int k = c * 2;  // Y0 U Y1 V
      ya[c] = a[k];
      ya[c + 1] = a[k + 2];
      yb[c] = b[k];
      yb[c + 1] = b[k + 2];
      u[c / 2] = static_cast<uint8_t>((a[k + 1] + b[k + 1] + 1) / 2);
      v[c / 2] = static_cast<uint8_t>((a[k + 3] + b[k + 3] + 1) / 2);
    }
  }
  return {};
}

V4l2Camera::~V4l2Camera() { close(); }

void V4l2Camera::close() {
  if (fd_ < 0) return;
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  (void)xioctl(fd_, VIDIOC_STREAMOFF, &type);
  for (const Buffer& b : buffers_)
    if (b.start) ::munmap(b.start, b.length);
  buffers_.clear();
  ::close(fd_);
  fd_ = -1;
}

Result<> V4l2Camera::fail(const std::string& what) {
  const std::string why = std::strerror(errno);
  close();
  return Error{ErrorCode::Io, "camera " + device_ + ": " + what + ": " + why};
}

Result<> V4l2Camera::open(const std::string& device, int width, int height) {
  close();
  device_ = device;
  identity_.clear();
  width_ = width;
  height_ = height;
  return start();
}

Result<> V4l2Camera::start() {
  const int width = width_, height = height_;
  fd_ = ::open(device_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) return Error{ErrorCode::Io, "cannot open camera " + device_ + ": " + std::strerror(errno)};
  v4l2_capability cap{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) < 0) return fail("not a V4L2 device (VIDIOC_QUERYCAP)");
  // A camera opened again must be the one the robot started with, not another that took its node.
  const std::string identity = std::string(reinterpret_cast<const char*>(cap.card)) + "' at '" + reinterpret_cast<const char*>(cap.bus_info);
  if (identity_.empty()) {
    identity_ = identity;
  } else if (identity != identity_) {
    close();
    return Error{ErrorCode::Refused, "camera " + device_ + " is now '" + identity + "', not the robot's camera '" + identity_ + "': plug the tool's camera back in"};
  }
  const uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
    errno = ENOTSUP;
    return fail("it cannot stream video capture");
  }
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<uint32_t>(width);
  fmt.fmt.pix.height = static_cast<uint32_t>(height);
  fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd_, VIDIOC_S_FMT, &fmt) < 0) return fail("cannot set YUYV " + std::to_string(width) + " x " + std::to_string(height));
  std::string refusal;
  if (fmt.fmt.pix.pixelformat != V4L2_PIX_FMT_YUYV) refusal = "offers " + fourcc(fmt.fmt.pix.pixelformat) + ", not YUYV";
  else if (fmt.fmt.pix.width != static_cast<uint32_t>(width) || fmt.fmt.pix.height != static_cast<uint32_t>(height))
    refusal = "offers " + std::to_string(fmt.fmt.pix.width) + " x " + std::to_string(fmt.fmt.pix.height) + ", not the " + std::to_string(width) + " x " +
              std::to_string(height) + " the camera model is calibrated for";
  else if (fmt.fmt.pix.field != V4L2_FIELD_NONE && fmt.fmt.pix.field != V4L2_FIELD_ANY)
    refusal = "delivers interlaced fields, not progressive frames";
  if (!refusal.empty()) {
    close();
    return Error{ErrorCode::Refused, "camera " + device_ + " " + refusal};
  }
  // some drivers leave bytesperline 0: then lines are packed
  bytesPerLine_ = std::max<std::size_t>(fmt.fmt.pix.bytesperline, static_cast<std::size_t>(width) * 2);
  v4l2_requestbuffers req{};
  req.count = 4;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &req) < 0 || req.count == 0) return fail("no memory-mapped buffers (VIDIOC_REQBUFS)");
  buffers_.assign(req.count, Buffer{});  // the driver may give more than asked: all of them are queued
  for (unsigned i = 0; i < req.count; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (xioctl(fd_, VIDIOC_QUERYBUF, &buf) < 0) return fail("VIDIOC_QUERYBUF");
    if (buf.length < bytesPerLine_ * static_cast<std::size_t>(height_)) {
      errno = EINVAL;
      return fail("a frame buffer of " + std::to_string(buf.length) + " bytes is too small for the frame");
    }
    void* p = ::mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
    if (p == MAP_FAILED) return fail("mmap of a frame buffer");
    buffers_[i] = {p, buf.length};
    if (xioctl(fd_, VIDIOC_QBUF, &buf) < 0) return fail("VIDIOC_QBUF");
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMON, &type) < 0) return fail("VIDIOC_STREAMON");
  return {};
}

void V4l2Camera::expose() {
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);
  exposedAt_.store(static_cast<int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec, std::memory_order_release);
}

Result<> V4l2Camera::grab(YuvFrame& out) {
  if (device_.empty()) return Error{ErrorCode::Io, "camera (none) is not open"};
  if (fd_ < 0)
    if (auto st = start(); !st) return st;
  Result<> st = capture(out);
  // The device failed (unplugged, a driver error, a stream that stalled): the next grab starts
  // from a fresh open. A frame the conversion refuses leaves the stream as it is.
  if (!st && (st.error().code == ErrorCode::Io || st.error().code == ErrorCode::Fault)) close();
  return st;
}

Result<> V4l2Camera::capture(YuvFrame& out) {
  const int64_t after = exposedAt_.load(std::memory_order_acquire);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) return Error{ErrorCode::Fault, "camera " + device_ + " delivered no frame within 1 s"};
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return Error{ErrorCode::Io, "camera " + device_ + ": poll: " + std::strerror(errno)};
    if (r == 0) continue;
    if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) return Error{ErrorCode::Io, "camera " + device_ + " is gone or failing (poll)"};
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_DQBUF, &buf) < 0) {
      if (errno == EAGAIN) continue;
      return Error{ErrorCode::Io, "camera " + device_ + ": VIDIOC_DQBUF: " + std::strerror(errno)};
    }
    const int64_t captured = static_cast<int64_t>(buf.timestamp.tv_sec) * 1000000000 + static_cast<int64_t>(buf.timestamp.tv_usec) * 1000;
    // a frame with an error, or captured before the exposure (on the monotonic clock, which the
    // timestamps of nearly every capture driver use): back to the driver, wait for the next
    const bool monotonic = (buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    const bool usable = buf.index < buffers_.size() && !(buf.flags & V4L2_BUF_FLAG_ERROR) && (!monotonic || captured >= after) &&
                        buf.bytesused >= bytesPerLine_ * static_cast<std::size_t>(height_);
    Result<> st;
    if (usable) st = fromYuyv(static_cast<const uint8_t*>(buffers_[buf.index].start), width_, height_, bytesPerLine_, out);
    if (xioctl(fd_, VIDIOC_QBUF, &buf) < 0) return Error{ErrorCode::Io, "camera " + device_ + ": VIDIOC_QBUF: " + std::strerror(errno)};
    if (usable) return st;
  }
}

}  // namespace labseq::vision
