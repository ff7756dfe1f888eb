#include "devices/platform/virtual_can.hpp"

#include <algorithm>

namespace labseq::platform {

VirtualCanBus::Port& VirtualCanBus::openPort() {
  auto port = std::make_unique<Port>();
  port->bus_ = this;
  port->ring_.resize(capacity_);
  ports_.push_back(std::move(port));
  return *ports_.back();
}

void VirtualCanBus::mute(uint32_t id, bool muted) {
  auto it = std::find(muted_.begin(), muted_.end(), id);
  if (muted && it == muted_.end()) muted_.push_back(id);
  if (!muted && it != muted_.end()) muted_.erase(it);
}

bool VirtualCanBus::Port::send(const CanFrame& frame) {
  VirtualCanBus& bus = *bus_;
  ++bus.sent_;
  if (std::find(bus.muted_.begin(), bus.muted_.end(), frame.id) != bus.muted_.end()) {
    ++bus.dropped_;
    return true;  // the sender cannot tell that nobody hears it
  }
  bool all = true;
  for (auto& p : bus.ports_)
    if (p.get() != this && !p->push(frame)) {
      ++bus.dropped_;
      all = false;
    }
  return all;
}

bool VirtualCanBus::Port::push(const CanFrame& frame) {
  if (size_ == ring_.size()) return false;
  ring_[(head_ + size_) % ring_.size()] = frame;
  ++size_;
  return true;
}

bool VirtualCanBus::Port::receive(CanFrame& frame) {
  if (size_ == 0) return false;
  frame = ring_[head_];
  head_ = (head_ + 1) % ring_.size();
  --size_;
  return true;
}

}  // namespace labseq::platform
