#include "devices/platform/socket_can.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fcntl.h>

namespace labseq::platform {

bool SocketCan::kernelHasAfCan() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

Result<std::unique_ptr<SocketCan>> SocketCan::open(const std::string& interface) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT)
      return Error{ErrorCode::Io, "no AF_CAN in this kernel (socket(PF_CAN, SOCK_RAW, CAN_RAW): " + std::string(std::strerror(err)) + ")"};
    return Error{ErrorCode::Io, "cannot create CAN_RAW socket: " + std::string(std::strerror(err))};
  }
  std::unique_ptr<SocketCan> bus(new SocketCan(fd));
  ifreq ifr{};
  if (interface.size() >= sizeof ifr.ifr_name) return Error{ErrorCode::Invalid, "CAN interface name too long: '" + interface + "'"};
  std::memcpy(ifr.ifr_name, interface.c_str(), interface.size() + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0)
    return Error{ErrorCode::Io, "no CAN interface '" + interface + "': " + std::string(std::strerror(errno))};
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0)
    return Error{ErrorCode::Io, "cannot bind CAN_RAW socket to '" + interface + "': " + std::string(std::strerror(errno))};
  return bus;
}

SocketCan::~SocketCan() {
  if (fd_ >= 0) ::close(fd_);
}

bool SocketCan::send(const CanFrame& frame) {
  can_frame f{};
  f.can_id = frame.id & CAN_SFF_MASK;
  f.can_dlc = frame.dlc > 8 ? 8 : frame.dlc;
  std::memcpy(f.data, frame.data, 8);
  return ::write(fd_, &f, sizeof f) == static_cast<ssize_t>(sizeof f);
}

bool SocketCan::receive(CanFrame& frame) {
  can_frame f{};
  for (;;) {
    const ssize_t n = ::read(fd_, &f, sizeof f);
    if (n != static_cast<ssize_t>(sizeof f)) return false;  // EAGAIN: nothing waiting
    if (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) continue;  // not ours
    frame.id = f.can_id & CAN_SFF_MASK;
    frame.dlc = f.can_dlc > 8 ? 8 : f.can_dlc;
    std::memcpy(frame.data, f.data, 8);
    return true;
  }
}

}  // namespace labseq::platform
