// Known colors and the paper's similarity measure, tabulated once per color set.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "devices/common/result.hpp"

namespace labseq::vision {

// A known color: its angle atan2(V, U) in the CCIR-601 U/V plane (script: `color blue angle 347deg`).
struct Color {
  std::string name;
  double angle = 0.0;  // radians
};

// s = rx/rxmax * exp(-f * |ry|/rymax) in the U/V plane rotated by the color's angle; rx <= 0 gives 0.
// rx/rxmax is clipped at 1 so that s fits [0, 1] (and a uint8 after quantization).
struct SimilarityParams {
  double rxMax = 64.0;  // chroma magnitude (U/V units) that counts as fully saturated
  double ryMax = 32.0;  // hue deviation (U/V units) that scales the exponential penalty
  double f = 3.0;       // how hard a hue deviation is punished relative to a saturation deviation
};

// Similarity of a signed chroma value (u, v without the +128 offset) to a color at `angle`.
double similarity(double u, double v, double angle, const SimilarityParams& p);

class ColorSet {
 public:
  static constexpr int kLutSize = 256 * 256;
  static int lutIndex(std::uint8_t u, std::uint8_t v) { return (int{u} << 8) | int{v}; }

  explicit ColorSet(SimilarityParams params = {}) : params_(params) {}

  // Adds a color and tabulates its similarity over all (U, V) bytes; refuses duplicate names.
  Result<> add(Color color);
  int find(std::string_view name) const;  // -1 when unknown
  int size() const { return static_cast<int>(colors_.size()); }
  const Color& color(int i) const { return colors_[static_cast<std::size_t>(i)]; }
  const std::vector<Color>& colors() const { return colors_; }
  const SimilarityParams& params() const { return params_; }
  // 256x256 table of round(255 * s), indexed by lutIndex(u, v) with the raw (offset) bytes.
  const std::uint8_t* lut(int i) const { return luts_[static_cast<std::size_t>(i)].data(); }

 private:
  SimilarityParams params_;
  std::vector<Color> colors_;
  std::vector<std::vector<std::uint8_t>> luts_;
};

}  // namespace labseq::vision
