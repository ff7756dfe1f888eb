#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "devices/vision/color_set.hpp"

using namespace labseq::vision;

TEST_CASE("similarity follows s = rx/rxmax * exp(-f |ry|/rymax)") {
  const SimilarityParams p{64.0, 32.0, 3.0};
  CHECK(similarity(64.0, 0.0, 0.0, p) == doctest::Approx(1.0));
  CHECK(similarity(32.0, 0.0, 0.0, p) == doctest::Approx(0.5));
  CHECK(similarity(32.0, 16.0, 0.0, p) == doctest::Approx(0.5 * std::exp(-1.5)));
  CHECK(similarity(32.0, -16.0, 0.0, p) == doctest::Approx(0.5 * std::exp(-1.5)));  // |ry|
  CHECK(similarity(-30.0, 0.0, 0.0, p) == 0.0);  // rx <= 0
  CHECK(similarity(0.0, 40.0, 0.0, p) == 0.0);
  CHECK(similarity(200.0, 0.0, 0.0, p) == doctest::Approx(1.0));  // clipped at full saturation
}

TEST_CASE("similarity is measured in the U/V plane rotated by the color angle") {
  const SimilarityParams p;
  const double a = 215.0 * std::numbers::pi / 180.0;
  const double r = 40.0;
  CHECK(similarity(r * std::cos(a), r * std::sin(a), a, p) == doctest::Approx(r / p.rxMax));
  const double b = a + 0.3;
  CHECK(similarity(r * std::cos(b), r * std::sin(b), a, p) == doctest::Approx(similarity(r * std::cos(0.3), r * std::sin(0.3), 0.0, p)));
}

TEST_CASE("a saturation deviation costs less than a hue deviation") {
  const SimilarityParams p;
  const double lessSaturated = similarity(48.0, 0.0, 0.0, p);
  const double hue15 = similarity(64.0 * std::cos(0.2618), 64.0 * std::sin(0.2618), 0.0, p);
  CHECK(lessSaturated > 2.0 * hue15);
}

TEST_CASE("the lookup table holds the quantized similarity of every (U, V) byte pair") {
  ColorSet set;
  REQUIRE(set.add(Color{"blue", 215.0 * std::numbers::pi / 180.0}));
  REQUIRE(set.add(Color{"red", 335.0 * std::numbers::pi / 180.0}));
  for (int u = 0; u < 256; u += 17) {
    for (int v = 0; v < 256; v += 13) {
      const double s = similarity(u - 128.0, v - 128.0, set.color(1).angle, set.params());
      CHECK(int{set.lut(1)[ColorSet::lutIndex(static_cast<std::uint8_t>(u), static_cast<std::uint8_t>(v))]} ==
            static_cast<int>(std::lround(255.0 * s)));
    }
  }
  CHECK(set.find("red") == 1);
  CHECK(set.find("green") == -1);
  CHECK_FALSE(set.add(Color{"blue", 0.0}));
  CHECK_FALSE(set.add(Color{"", 0.0}));
}
