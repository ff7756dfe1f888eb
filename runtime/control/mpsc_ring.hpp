#pragma once
// Multi-producer single-consumer ring: the network threads -> the runtime loop's commands (the
// other direction is the common SpscRing, devices/common/spsc_ring.hpp). Vyukov's bounded queue: a
// sequence number per slot, one CAS per push. Never blocks or takes a lock: push() on a full ring
// and pop() on an empty one return false. The capacity is a power of two fixed at compile time;
// the slots are allocated once, up front.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <optional>
#include <utility>

#include "devices/common/spsc_ring.hpp"  // kCacheLine

namespace labseq::control {

template <class T, std::size_t N>
class MpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "capacity must be a power of two");
  struct Slot {
    std::atomic<std::size_t> seq;
    std::optional<T> value;
  };

 public:
  MpscRing() : slots_(new Slot[N]) {
    for (std::size_t i = 0; i < N; ++i) slots_[i].seq.store(i, std::memory_order_relaxed);
  }
  MpscRing(const MpscRing&) = delete;
  MpscRing& operator=(const MpscRing&) = delete;

  // Any thread.
  bool push(T&& value) {
    std::size_t pos = head_.load(std::memory_order_relaxed);
    for (;;) {
      Slot& s = slots_[pos & (N - 1)];
      const std::size_t seq = s.seq.load(std::memory_order_acquire);
      const auto diff = static_cast<std::ptrdiff_t>(seq) - static_cast<std::ptrdiff_t>(pos);
      if (diff == 0) {
        if (head_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
          s.value.emplace(std::move(value));
          s.seq.store(pos + 1, std::memory_order_release);
          return true;
        }
      } else if (diff < 0) {
        return false;  // full
      } else {
        pos = head_.load(std::memory_order_relaxed);
      }
    }
  }
  // The one consumer.
  bool pop(T& out) {
    Slot& s = slots_[tail_ & (N - 1)];
    const std::size_t seq = s.seq.load(std::memory_order_acquire);
    if (static_cast<std::ptrdiff_t>(seq) - static_cast<std::ptrdiff_t>(tail_ + 1) < 0) return false;  // empty
    out = std::move(*s.value);
    s.value.reset();
    s.seq.store(tail_ + N, std::memory_order_release);
    ++tail_;
    return true;
  }
  static constexpr std::size_t capacity() { return N; }

 private:
  std::unique_ptr<Slot[]> slots_;
  alignas(kCacheLine) std::atomic<std::size_t> head_{0};
  alignas(kCacheLine) std::size_t tail_ = 0;
};

}  // namespace labseq::control
