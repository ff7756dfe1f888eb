#pragma once
// Latest-value channel from one writer thread to one reader thread: the writer never waits and
// never fails, the reader always gets the most recent complete value (three slots, one atomic).
#include <array>
#include <atomic>
#include <cstdint>

namespace labseq::arm {

template <typename T>
class TripleBuffer {
 public:
  void write(const T& v) {
    slots_[back_] = v;
    back_ = middle_.exchange(static_cast<uint8_t>(back_ | kFresh), std::memory_order_acq_rel) & kIndex;
  }
  // The latest value written (or T{} if none yet).
  T read() {
    if (middle_.load(std::memory_order_acquire) & kFresh)
      front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return slots_[front_];
  }

 private:
  static constexpr uint8_t kIndex = 3, kFresh = 4;
  std::array<T, 3> slots_{};
  std::atomic<uint8_t> middle_{1};
  uint8_t back_ = 0;   // writer's slot
  uint8_t front_ = 2;  // reader's slot
};

}  // namespace labseq::arm
