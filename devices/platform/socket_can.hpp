// Linux SocketCAN (raw CAN_RAW sockets on can0, vcan0, ...), non-blocking.
#pragma once

#include "devices/common/result.hpp"
#include "devices/platform/can_bus.hpp"

#include <memory>
#include <string>

namespace labseq::platform {

class SocketCan : public CanBus {
 public:
  // Fails with a clear message when the kernel has no AF_CAN or the interface does not exist.
  static Result<std::unique_ptr<SocketCan>> open(const std::string& interface);
  // True when socket(PF_CAN, SOCK_RAW, CAN_RAW) works in this kernel.
  static bool kernelHasAfCan();
  ~SocketCan() override;
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;

  bool send(const CanFrame& frame) override;
  bool receive(CanFrame& frame) override;

 private:
  explicit SocketCan(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace labseq::platform
