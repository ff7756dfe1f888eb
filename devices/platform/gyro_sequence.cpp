#include "devices/platform/gyro_sequence.hpp"

namespace labseq::platform {

GyroSequence::Verdict GyroSequence::accept(uint8_t sequence, double now) {
  if (now - windowStart_ >= windowSeconds) {
    windowStart_ = now;
    window_ = 0;
  }
  if (!started_) {
    started_ = true;
    last_ = sequence;
    return Verdict::Fresh;
  }
  const auto missing = static_cast<uint8_t>(sequence - last_ - 1);  // modulo 256
  if (sequence == last_ || missing >= 128) {  // the same sample again, or one older than the last
    ++repeats_;
    ++window_;
    return Verdict::Stale;
  }
  if (missing > 0) {
    lost_ += missing;
    window_ += missing;
    gapFrom_ = last_;
    gapTo_ = sequence;
  }
  last_ = sequence;
  return Verdict::Fresh;
}

}  // namespace labseq::platform
