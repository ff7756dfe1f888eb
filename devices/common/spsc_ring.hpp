#pragma once
// Single-producer single-consumer ring of fixed capacity, the one used between threads everywhere
// (the arm's realtime loop, the server's loop -> network events). Wait-free: push() on a full
// ring and pop() on an empty one return false; acquire/release on the two indices only, each side
// caching the other's index so the common case touches one shared cache line. The slots are
// allocated once, at construction: pushing and popping never allocate beyond what moving or
// copying a T does. One thread pushes, one thread pops.
#include <array>
#include <atomic>
#include <cstddef>
#include <memory>
#include <optional>
#include <utility>

namespace labseq {

inline constexpr std::size_t kCacheLine = 64;

template <class T, std::size_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "capacity must be a power of two");

 public:
  SpscRing() : slots_(std::make_unique<std::array<std::optional<T>, N>>()) {}
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer side only.
  bool push(T&& value) { return emplace(std::move(value)); }
  bool push(const T& value) { return emplace(value); }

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

  // Either side; exact only when the other side is idle.
  std::size_t sizeApprox() const { return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire); }
  static constexpr std::size_t capacity() { return N; }

 private:
  template <class U>
  bool emplace(U&& value) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tailCache_ >= N) {
      tailCache_ = tail_.load(std::memory_order_acquire);
      if (head - tailCache_ >= N) return false;
    }
    (*slots_)[head & (N - 1)].emplace(std::forward<U>(value));
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  std::unique_ptr<std::array<std::optional<T>, N>> slots_;
  alignas(kCacheLine) std::atomic<std::size_t> head_{0};
  std::size_t tailCache_ = 0;  // producer's view of tail_
  alignas(kCacheLine) std::atomic<std::size_t> tail_{0};
  std::size_t headCache_ = 0;  // consumer's view of head_
};

}  // namespace labseq
