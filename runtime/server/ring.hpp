#pragma once
// Fixed-capacity lock-free rings between the runtime loop and the network threads.
//   SpscRing: one producer, one consumer (the loop -> the network thread's events).
//   MpscRing: any number of producers, one consumer (network threads -> the loop's commands);
//             Vyukov's bounded queue: a sequence number per slot, one CAS per push.
// Neither ever blocks or takes a lock: push() on a full ring and pop() on an empty one return false.
// The capacity is a power of two fixed at compile time; the slots are allocated once, up front.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <optional>
#include <utility>

namespace labseq::server {

inline constexpr std::size_t kCacheLine = 64;

template <class T, std::size_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "capacity must be a power of two");

 public:
  SpscRing() : slots_(std::make_unique<std::array<std::optional<T>, N>>()) {}
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer side only.
  bool push(T&& value) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tailCache_ >= N) {
      tailCache_ = tail_.load(std::memory_order_acquire);
      if (head - tailCache_ >= N) return false;
    }
    (*slots_)[head & (N - 1)].emplace(std::move(value));
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  // Consumer side only.
  bool pop(T& out) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == headCache_) {
      headCache_ = head_.load(std::memory_order_acquire);
      if (tail == headCache_) return false;
    }
    auto& slot = (*slots_)[tail & (N - 1)];
    out = std::move(*slot);
    slot.reset();
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  std::size_t sizeApprox() const { return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire); }
  static constexpr std::size_t capacity() { return N; }

 private:
  std::unique_ptr<std::array<std::optional<T>, N>> slots_;
  alignas(kCacheLine) std::atomic<std::size_t> head_{0};
  std::size_t tailCache_ = 0;  // producer's view of tail_
  alignas(kCacheLine) std::atomic<std::size_t> tail_{0};
  std::size_t headCache_ = 0;  // consumer's view of head_
};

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

}  // namespace labseq::server
