// CAN bus interface: classic CAN 2.0 frames, non-blocking send and receive.
#pragma once

#include <cstdint>

namespace labseq::platform {

struct CanFrame {
  uint32_t id = 0;  // 11-bit standard identifier
  uint8_t dlc = 0;
  uint8_t data[8] = {};
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  // Both return false instead of blocking: send when the bus or queue is full, receive when
  // no frame is waiting.
  virtual bool send(const CanFrame& frame) = 0;
  virtual bool receive(CanFrame& frame) = 0;
};

}  // namespace labseq::platform
