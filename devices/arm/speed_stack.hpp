#pragma once
// pushspeed / popspeed: the current speed scale is the product of the pushed scales; bounded
// depth, storage inside the object (no allocation).
#include "devices/common/result.hpp"

#include <array>
#include <cstdio>

namespace labseq::arm {

class SpeedStack {
 public:
  static constexpr int kMaxDepth = 16;
  Result<> push(double scale) {
    if (!(scale > 0.0) || scale > 1.0)
      return Error{ErrorCode::Invalid, fmt("pushspeed %g: a scale must be in (0, 1]", scale)};
    if (depth_ == kMaxDepth) return Error{ErrorCode::Refused, fmt("pushspeed: more than %g nested levels", double{kMaxDepth})};
    saved_[depth_++] = current_;
    current_ *= scale;
    return {};
  }
  Result<> pop() {
    if (depth_ == 0) return Error{ErrorCode::Refused, "popspeed without a matching pushspeed"};
    current_ = saved_[--depth_];
    return {};
  }
  double scale() const { return current_; }
  int depth() const { return depth_; }

 private:
  static std::string fmt(const char* f, double v) {
    char b[96];
    std::snprintf(b, sizeof b, f, v);
    return b;
  }
  std::array<double, kMaxDepth> saved_{};
  int depth_ = 0;
  double current_ = 1.0;
};

}  // namespace labseq::arm
