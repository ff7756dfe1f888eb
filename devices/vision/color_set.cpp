#include "devices/vision/color_set.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace labseq::vision {

double similarity(double u, double v, double angle, double rxMax, double ryMax, double f) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  const double rx = c * u + s * v;
  const double ry = -s * u + c * v;
  if (rx <= 0.0) {
    return 0.0;
  }
  return std::min(1.0, rx / rxMax) * std::exp(-f * std::abs(ry) / ryMax);
}

Result<> ColorSet::add(Color color) {
  if (color.name.empty()) {
    return Error{ErrorCode::Invalid, "a color needs a name"};
  }
  if (find(color.name) >= 0) {
    return Error{ErrorCode::Invalid, "color '" + color.name + "' defined twice"};
  }
  const SimilarityParams& p = params_;
  if (!(p.f > 0.0) || !(p.rxMax > 0.0) || !(p.ryMax > 0.0) || !(p.minChroma > 0.0) || !(p.minPresence > 0.0)) {
    return Error{ErrorCode::Invalid, "similarity parameters must be positive (f, rxmax, rymax, minimum chroma, presence)"};
  }
  const double c = std::cos(color.angle);
  const double s = std::sin(color.angle);
  std::vector<std::uint8_t> fixed;
  std::vector<std::uint16_t> components;
  if (p.normalisation == Normalisation::Fixed) {
    fixed.resize(kLutSize);
  } else {
    components.resize(kLutSize);
  }
  for (int u = 0; u < 256; ++u) {
    for (int v = 0; v < 256; ++v) {
      const auto i = static_cast<std::size_t>((u << 8) | v);
      if (p.normalisation == Normalisation::Fixed) {
        const double sim = similarity(u - 128.0, v - 128.0, color.angle, p.rxMax, p.ryMax, p.f);
        fixed[i] = static_cast<std::uint8_t>(std::lround(255.0 * sim));
        continue;
      }
      const double rx = c * (u - 128.0) + s * (v - 128.0);
      const double ry = std::abs(-s * (u - 128.0) + c * (v - 128.0));
      if (rx > 0.0) {
        const long x = std::min(255L, std::lround(rx));
        const long y = std::min(255L, std::lround(ry));
        components[i] = static_cast<std::uint16_t>((x << 8) | y);
      }
    }
  }
  colors_.push_back(std::move(color));
  fixed_.push_back(std::move(fixed));
  components_.push_back(std::move(components));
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

std::uint8_t ColorSet::similarities(int i, const std::uint16_t* index, std::size_t n, std::uint8_t* out) const {
  std::uint8_t best = 0;
  if (params_.normalisation == Normalisation::Fixed) {
    const std::uint8_t* lut = fixed_[static_cast<std::size_t>(i)].data();
    for (std::size_t k = 0; k < n; ++k) {
      out[k] = lut[index[k]];
      best = std::max(best, out[k]);
    }
    return best;
  }
  const std::uint16_t* comp = components_[static_cast<std::size_t>(i)].data();
  int rxMax = 0;
  int ryMax = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const int c = comp[index[k]];
    rxMax = std::max(rxMax, c >> 8);
    ryMax = std::max(ryMax, c & 0xFF);  // 0 where rx <= 0: only pixels that can be similar count
  }
  const double rxNorm = std::max(static_cast<double>(rxMax), params_.minChroma);
  const double ryNorm = std::max(static_cast<double>(ryMax), params_.minChroma);
  // s = rx * scale[|ry|]: one exponential per |ry| value and frame instead of one per pixel.
  std::array<float, 256> scale{};
  for (int y = 0; y <= ryMax; ++y) {
    scale[static_cast<std::size_t>(y)] = static_cast<float>(255.0 / rxNorm * std::exp(-params_.f * y / ryNorm));
  }
  for (std::size_t k = 0; k < n; ++k) {
    const int c = comp[index[k]];
    const float s = static_cast<float>(c >> 8) * scale[static_cast<std::size_t>(c & 0xFF)] + 0.5F;
    out[k] = static_cast<std::uint8_t>(std::min(255.0F, s));
    best = std::max(best, out[k]);
  }
  if (best < 255.0 * params_.minPresence) {
    std::fill(out, out + n, std::uint8_t{0});
    return 0;
  }
  return best;
}

}  // namespace labseq::vision
