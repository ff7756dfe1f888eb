// Waiting for a driver thread to react, with a generous limit (the machine may be loaded).
#pragma once

#include <chrono>
#include <thread>

namespace labseq::test {

template <class Pred>
bool waitFor(Pred pred, double seconds = 3.0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return pred();
}

inline void sleepSeconds(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

}  // namespace labseq::test
