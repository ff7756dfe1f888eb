#pragma once
// Rate limit for log lines a remote peer can cause (wrong tokens, refused or timed-out
// connections): at most `burst` lines per window for one kind of event; the rest are counted and
// the count is reported once the window is over, so an attacker cannot flood the log but the
// operator still learns how many there were.
#include <chrono>
#include <cstddef>
#include <string>

namespace labseq::server {

class LogLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  LogLimiter(std::size_t burst, Clock::duration window) : burst_(burst), window_(window) {}

  // True when this event may be logged now; false when it was only counted. `who` is kept as
  // the latest suppressed peer for the summary.
  bool allow(Clock::time_point now, const std::string& who) {
    roll(now);
    if (logged_ < burst_) {
      ++logged_;
      return true;
    }
    ++suppressed_;
    latest_ = who;
    return false;
  }
  // Once the window in which events were suppressed is over: their count (and the latest peer),
  // reset to zero; otherwise 0.
  std::size_t takeSuppressed(Clock::time_point now, std::string& latest) {
    if (now - start_ < window_ || suppressed_ == 0) return 0;
    std::size_t n = suppressed_;
    latest = latest_;
    suppressed_ = 0;
    roll(now);
    return n;
  }

 private:
  void roll(Clock::time_point now) {
    if (now - start_ < window_ || suppressed_ != 0) return;  // a summary is still owed
    start_ = now;
    logged_ = 0;
  }
  std::size_t burst_;
  Clock::duration window_;
  Clock::time_point start_{};
  std::size_t logged_ = 0, suppressed_ = 0;
  std::string latest_;
};

}  // namespace labseq::server
