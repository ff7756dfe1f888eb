#include "devices/vision/color_set.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::vision {

double similarity(double u, double v, double angle, const SimilarityParams& p) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  const double rx = c * u + s * v;
  const double ry = -s * u + c * v;
  if (rx <= 0.0) {
    return 0.0;
  }
  return std::min(1.0, rx / p.rxMax) * std::exp(-p.f * std::abs(ry) / p.ryMax);
}

Result<> ColorSet::add(Color color) {
  if (color.name.empty()) {
    return Error{ErrorCode::Invalid, "a color needs a name"};
  }
  if (find(color.name) >= 0) {
    return Error{ErrorCode::Invalid, "color '" + color.name + "' defined twice"};
  }
  std::vector<std::uint8_t> lut(kLutSize);
  for (int u = 0; u < 256; ++u) {
    for (int v = 0; v < 256; ++v) {
      const double s = similarity(u - 128.0, v - 128.0, color.angle, params_);
      lut[static_cast<std::size_t>((u << 8) | v)] = static_cast<std::uint8_t>(std::lround(255.0 * s));
    }
  }
  colors_.push_back(std::move(color));
  luts_.push_back(std::move(lut));
  return {};
}

int ColorSet::find(std::string_view name) const {
  for (std::size_t i = 0; i < colors_.size(); ++i) {
    if (colors_[i].name == name) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace labseq::vision
