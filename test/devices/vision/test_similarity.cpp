#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "devices/vision/color_set.hpp"

using namespace labseq::vision;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::uint16_t index(double u, double v) {
  return static_cast<std::uint16_t>(ColorSet::lutIndex(static_cast<std::uint8_t>(std::lround(128.0 + u)),
                                                       static_cast<std::uint8_t>(std::lround(128.0 + v))));
}

// Chroma pixels (u, v without offset) as lutIndex values.
std::vector<std::uint16_t> pixels(const std::vector<std::pair<double, double>>& uv) {
  std::vector<std::uint16_t> out;
  for (const auto& [u, v] : uv) {
    out.push_back(index(u, v));
  }
  return out;
}

std::vector<std::uint8_t> similarities(const ColorSet& set, int color, const std::vector<std::uint16_t>& px) {
  std::vector<std::uint8_t> out(px.size());
  (void)set.similarities(color, px.data(), px.size(), out.data());
  return out;
}

}  // namespace

TEST_CASE("similarity follows s = rx/rxmax * exp(-f |ry|/rymax)") {
  CHECK(similarity(64.0, 0.0, 0.0, 64.0, 32.0, 3.0) == doctest::Approx(1.0));
  CHECK(similarity(32.0, 0.0, 0.0, 64.0, 32.0, 3.0) == doctest::Approx(0.5));
  CHECK(similarity(32.0, 16.0, 0.0, 64.0, 32.0, 3.0) == doctest::Approx(0.5 * std::exp(-1.5)));
  CHECK(similarity(32.0, -16.0, 0.0, 64.0, 32.0, 3.0) == doctest::Approx(0.5 * std::exp(-1.5)));  // |ry|
  CHECK(similarity(-30.0, 0.0, 0.0, 64.0, 32.0, 3.0) == 0.0);  // rx <= 0
  CHECK(similarity(0.0, 40.0, 0.0, 64.0, 32.0, 3.0) == 0.0);
  CHECK(similarity(200.0, 0.0, 0.0, 64.0, 32.0, 3.0) == doctest::Approx(1.0));  // clipped at full saturation
}

TEST_CASE("similarity is measured in the U/V plane rotated by the color angle") {
  const double a = 215.0 * kDeg;
  const double r = 40.0;
  CHECK(similarity(r * std::cos(a), r * std::sin(a), a, 64.0, 32.0, 3.0) == doctest::Approx(r / 64.0));
  const double b = a + 0.3;
  CHECK(similarity(r * std::cos(b), r * std::sin(b), a, 64.0, 32.0, 3.0) ==
        doctest::Approx(similarity(r * std::cos(0.3), r * std::sin(0.3), 0.0, 64.0, 32.0, 3.0)));
}

TEST_CASE("a saturation deviation costs less than a hue deviation") {
  const double lessSaturated = similarity(48.0, 0.0, 0.0, 64.0, 32.0, 3.0);
  const double hue15 = similarity(64.0 * std::cos(15 * kDeg), 64.0 * std::sin(15 * kDeg), 0.0, 64.0, 32.0, 3.0);
  CHECK(lessSaturated > 2.0 * hue15);
}

TEST_CASE("the paper's normalisation divides by the maxima of rx and |ry| in the image searched") {
  ColorSet set;  // Normalisation::ImageMaxima is the default
  REQUIRE(set.params().normalisation == Normalisation::ImageMaxima);
  REQUIRE(set.add(Color{"red", 0.0}));
  // rx values 50, 25, 40 and |ry| values 0, 0, 20 (rx > 0 everywhere): rxmax = 50, |ry|max = 20
  const std::vector<std::uint16_t> px = pixels({{50, 0}, {25, 0}, {40, -20}, {-30, 45}});
  const std::vector<std::uint8_t> s = similarities(set, 0, px);
  CHECK(int{s[0]} == 255);
  CHECK(int{s[1]} == static_cast<int>(std::lround(255.0 * 25.0 / 50.0)));
  CHECK(int{s[2]} == static_cast<int>(std::lround(255.0 * 40.0 / 50.0 * std::exp(-3.0))));
  CHECK(int{s[3]} == 0);  // rx <= 0; its |ry| of 45 is not a maximum of the formula's domain
}

TEST_CASE("with the paper's normalisation the similarity does not change with the chroma gain of the illumination") {
  const std::vector<std::pair<double, double>> bright{{60, 0}, {52, 14}, {30, -8}, {20, 40}, {3, -2}, {-40, 10}};
  std::vector<std::pair<double, double>> dark;
  for (const auto& [u, v] : bright) {
    dark.emplace_back(0.5 * u, 0.5 * v);
  }
  ColorSet paper;
  REQUIRE(paper.add(Color{"c", 0.0}));
  SimilarityParams fixedParams;
  fixedParams.normalisation = Normalisation::Fixed;
  ColorSet fixed(fixedParams);
  REQUIRE(fixed.add(Color{"c", 0.0}));
  const std::vector<std::uint8_t> pb = similarities(paper, 0, pixels(bright));
  const std::vector<std::uint8_t> pd = similarities(paper, 0, pixels(dark));
  const std::vector<std::uint8_t> fb = similarities(fixed, 0, pixels(bright));
  const std::vector<std::uint8_t> fd = similarities(fixed, 0, pixels(dark));
  for (std::size_t i = 0; i < bright.size(); ++i) {
    CAPTURE(i);
    CHECK(std::abs(int{pb[i]} - int{pd[i]}) <= 12);  // up to the rounding of half-size chroma values
  }
  CHECK(int{fd[0]} < int{fb[0]} - 100);  // the fixed constants follow the gain
}

TEST_CASE("an image without color is not normalised up to full similarity") {
  ColorSet set;
  REQUIRE(set.add(Color{"blue", 347.0 * kDeg}));
  const std::vector<std::uint16_t> px = pixels({{3, -2}, {1, 0}, {-2, 1}, {2, 2}});
  std::vector<std::uint8_t> out(px.size());
  const std::uint8_t best = set.similarities(0, px.data(), px.size(), out.data());
  CHECK(int{best} < 255 / 2);  // the maxima are floored at minChroma (8 U/V units)
}

TEST_CASE("the fixed variant tabulates the quantized similarity of every (U, V) byte pair") {
  SimilarityParams p;
  p.normalisation = Normalisation::Fixed;
  ColorSet set(p);
  REQUIRE(set.add(Color{"blue", 215.0 * kDeg}));
  REQUIRE(set.add(Color{"red", 335.0 * kDeg}));
  for (int u = 0; u < 256; u += 17) {
    for (int v = 0; v < 256; v += 13) {
      const std::uint16_t i = static_cast<std::uint16_t>(ColorSet::lutIndex(static_cast<std::uint8_t>(u), static_cast<std::uint8_t>(v)));
      std::uint8_t s = 0;
      (void)set.similarities(1, &i, 1, &s);
      const double want = similarity(u - 128.0, v - 128.0, set.color(1).angle, p.rxMax, p.ryMax, p.f);
      CHECK(int{s} == static_cast<int>(std::lround(255.0 * want)));
    }
  }
  CHECK(set.find("red") == 1);
  CHECK(set.find("green") == -1);
  CHECK_FALSE(set.add(Color{"blue", 0.0}));
  CHECK_FALSE(set.add(Color{"", 0.0}));
  SimilarityParams bad;
  bad.f = 0.0;
  ColorSet refused(bad);
  CHECK_FALSE(refused.add(Color{"blue", 0.0}));
}
