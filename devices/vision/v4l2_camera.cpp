#include "devices/vision/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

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
  for (unsigned i = 0; i < count_; ++i)
    if (buffers_[i].start) ::munmap(buffers_[i].start, buffers_[i].length);
  buffers_ = {};
  count_ = 0;
  ::close(fd_);
  fd_ = -1;
}

Result<> V4l2Camera::fail(const std::string& what) {
  const std::string why = std::strerror(errno);
  close();
  return Error{ErrorCode::Io, "camera " + device_ + ": " + what + ": " + why};
}

Result<> V4l2Camera::open(int index, int width, int height) {
  close();
  device_ = "/dev/video" + std::to_string(index);
  fd_ = ::open(device_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) return Error{ErrorCode::Io, "cannot open camera " + device_ + ": " + std::strerror(errno)};
  v4l2_capability cap{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) < 0) return fail("not a V4L2 device (VIDIOC_QUERYCAP)");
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
  if (fmt.fmt.pix.pixelformat != V4L2_PIX_FMT_YUYV) {
    const std::string got = fourcc(fmt.fmt.pix.pixelformat);
    close();
    return Error{ErrorCode::Refused, "camera " + device_ + " offers " + got + ", not YUYV"};
  }
  width_ = static_cast<int>(fmt.fmt.pix.width);
  height_ = static_cast<int>(fmt.fmt.pix.height);
  bytesPerLine_ = fmt.fmt.pix.bytesperline;
  v4l2_requestbuffers req{};
  req.count = buffers_.size();
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &req) < 0 || req.count == 0) return fail("no memory-mapped buffers (VIDIOC_REQBUFS)");
  count_ = std::min<unsigned>(req.count, buffers_.size());
  for (unsigned i = 0; i < count_; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (xioctl(fd_, VIDIOC_QUERYBUF, &buf) < 0) return fail("VIDIOC_QUERYBUF");
    void* p = ::mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
    if (p == MAP_FAILED) return fail("mmap of a frame buffer");
    buffers_[i] = {p, buf.length};
    if (xioctl(fd_, VIDIOC_QBUF, &buf) < 0) return fail("VIDIOC_QBUF");
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMON, &type) < 0) return fail("VIDIOC_STREAMON");
  return {};
}

Result<> V4l2Camera::grab(YuvFrame& out) {
  if (fd_ < 0) return Error{ErrorCode::Io, "camera " + (device_.empty() ? std::string("(none)") : device_) + " is not open"};
  pollfd p{fd_, POLLIN, 0};
  int r;
  do r = ::poll(&p, 1, 1000);
  while (r < 0 && errno == EINTR);
  if (r == 0) return Error{ErrorCode::Fault, "camera " + device_ + " delivered no frame within 1 s"};
  if (r < 0) return Error{ErrorCode::Io, "camera " + device_ + ": poll: " + std::strerror(errno)};
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_DQBUF, &buf) < 0) return Error{ErrorCode::Io, "camera " + device_ + ": VIDIOC_DQBUF: " + std::strerror(errno)};
  Result<> st = Error{ErrorCode::Fault, "camera " + device_ + " delivered a short frame (" + std::to_string(buf.bytesused) + " bytes)"};
  if (buf.index < count_ && buf.bytesused >= bytesPerLine_ * static_cast<std::size_t>(height_) && !(buf.flags & V4L2_BUF_FLAG_ERROR))
    st = fromYuyv(static_cast<const uint8_t*>(buffers_[buf.index].start), width_, height_, bytesPerLine_, out);
  if (xioctl(fd_, VIDIOC_QBUF, &buf) < 0) return Error{ErrorCode::Io, "camera " + device_ + ": VIDIOC_QBUF: " + std::strerror(errno)};
  return st;
}

}  // namespace labseq::vision
