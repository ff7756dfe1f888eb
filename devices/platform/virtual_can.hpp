// In-process CAN bus for tests and dry runs: every frame sent on one port is delivered to all
// other ports. Single-threaded; queues are preallocated, so send/receive never allocate.
#pragma once

#include "devices/platform/can_bus.hpp"

#include <memory>
#include <vector>

namespace labseq::platform {

class VirtualCanBus {
 public:
  class Port : public CanBus {
   public:
    bool send(const CanFrame& frame) override;
    bool receive(CanFrame& frame) override;

   private:
    friend class VirtualCanBus;
    bool push(const CanFrame& frame);
    VirtualCanBus* bus_ = nullptr;
    std::vector<CanFrame> ring_;
    size_t head_ = 0, size_ = 0;
  };

  explicit VirtualCanBus(size_t queueFrames = 256) : capacity_(queueFrames) {}
  Port& openPort();

  // Fault injection: frames with this identifier are silently lost (a dead node or a cut wire).
  void mute(uint32_t id, bool muted);
  uint64_t framesSent() const { return sent_; }
  uint64_t framesDropped() const { return dropped_; }  // lost to muting or full queues

 private:
  size_t capacity_;
  std::vector<std::unique_ptr<Port>> ports_;
  std::vector<uint32_t> muted_;
  uint64_t sent_ = 0, dropped_ = 0;
};

}  // namespace labseq::platform
