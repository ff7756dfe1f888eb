// The gyro's 8-bit sequence counter, checked frame by frame: a gap (frames lost on the bus) or a
// repeat (the node resent an old sample: stale) is counted; too many within one window means the
// stream cannot be trusted. Allocation-free.
#pragma once

#include <cstdint>

namespace labseq::platform {

class GyroSequence {
 public:
  enum class Verdict : uint8_t { Fresh, Stale };

  // A frame with `sequence` arrived at `now` (s). Stale: the same counter as the last frame, or an
  // older one (up to 127 behind): its sample must not be used. A gap is counted; the frame is fresh.
  Verdict accept(uint8_t sequence, double now);

  uint32_t lost() const { return lost_; }          // frames missing in gaps since construction
  uint32_t repeats() const { return repeats_; }    // stale (repeated or older) frames since construction
  // Lost plus stale frames in the current window (windowSeconds long, restarted when it ends).
  int irregularInWindow() const { return window_; }
  uint8_t last() const { return last_; }
  uint8_t lastGapFrom() const { return gapFrom_; }  // the counters around the latest gap
  uint8_t lastGapTo() const { return gapTo_; }

  double windowSeconds = 1.0;

 private:
  bool started_ = false;
  uint8_t last_ = 0, gapFrom_ = 0, gapTo_ = 0;
  uint32_t lost_ = 0, repeats_ = 0;
  int window_ = 0;
  double windowStart_ = 0;
};

}  // namespace labseq::platform
