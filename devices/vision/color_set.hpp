// Known colors and the paper's similarity measure, tabulated once per color set.
#pragma once

#include <cstddef>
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

// What rxmax and |ry|max of s = rx/rxmax * exp(-f * |ry|/|ry|max) are.
enum class Normalisation {
  ImageMaxima,  // the paper: the maxima of rx and |ry| in the image searched (per color)
  Fixed,        // constants rxMax and ryMax (labseq's variant before issue 17)
};

struct SimilarityParams {
  Normalisation normalisation = Normalisation::ImageMaxima;
  double rxMax = 64.0;  // Fixed: chroma magnitude (U/V units) that counts as fully saturated
  double ryMax = 32.0;  // Fixed: hue deviation (U/V units) that scales the exponential penalty
  double f = 3.0;       // how hard a hue deviation is punished relative to a saturation deviation
  // ImageMaxima: normalising by the image's maxima drops the absolute scale, so presence is decided
  // on the normalised value: a color whose best pixel is below minPresence is absent (its best is
  // then chroma noise or another color's label). Both maxima are floored at minChroma (U/V units)
  // so that a grey image is not normalised up to full similarity from its noise.
  double minChroma = 8.0;
  double minPresence = 0.45;
};

// s = min(1, rx/rxMax) * exp(-f * |ry|/ryMax) for a signed chroma value (u, v without the +128
// offset) in the U/V plane rotated by `angle`; rx <= 0 gives 0. The clip keeps s in [0, 1].
double similarity(double u, double v, double angle, double rxMax, double ryMax, double f);

class ColorSet {
 public:
  static constexpr int kLutSize = 256 * 256;
  static int lutIndex(std::uint8_t u, std::uint8_t v) { return (int{u} << 8) | int{v}; }

  explicit ColorSet(SimilarityParams params = {}) : params_(params) {}

  // Adds a color and tabulates it over all (U, V) bytes; refuses duplicate names and bad parameters.
  Result<> add(Color color);
  int find(std::string_view name) const;  // -1 when unknown
  int size() const { return static_cast<int>(colors_.size()); }
  const Color& color(int i) const { return colors_[static_cast<std::size_t>(i)]; }
  const std::vector<Color>& colors() const { return colors_; }
  const SimilarityParams& params() const { return params_; }

  // round(255 * s) of color i for n chroma pixels given as lutIndex(u, v); returns the best value.
  // ImageMaxima takes the maxima from these pixels first (rx over all, |ry| over those with rx > 0)
  // and gives 0 everywhere when the color is absent (see SimilarityParams). Allocation-free.
  std::uint8_t similarities(int i, const std::uint16_t* index, std::size_t n, std::uint8_t* out) const;

 private:
  SimilarityParams params_;
  std::vector<Color> colors_;
  // Fixed: round(255 * s) per lutIndex. ImageMaxima: (round(rx) << 8) | round(|ry|) per lutIndex,
  // 0 where rx <= 0, both clipped at 255.
  std::vector<std::vector<std::uint8_t>> fixed_;
  std::vector<std::vector<std::uint16_t>> components_;
};

}  // namespace labseq::vision
