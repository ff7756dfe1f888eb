// The simulated sensors' normal samples (ziggurat): the distribution, its tails, determinism.
#include "devices/platform/normal_noise.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using labseq::platform::NormalNoise;

namespace {
double normalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
}  // namespace

TEST_CASE("normal noise: two million samples have the standard normal's moments, tails and distribution function") {
  NormalNoise noise(12345);
  const int n = 2000000;
  std::vector<double> v(n);
  double sum = 0, sum2 = 0, sum4 = 0;
  int beyond1 = 0, beyond2 = 0, beyond3 = 0, tail = 0, negativeTail = 0;
  for (double& x : v) {
    x = noise();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
    beyond1 += std::abs(x) > 1;
    beyond2 += std::abs(x) > 2;
    beyond3 += std::abs(x) > 3;
    tail += std::abs(x) > 3.442619855899;  // the ziggurat's base layer: drawn by the tail method
    negativeTail += x < -3.442619855899;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  CHECK(std::abs(mean) < 0.003);             // sigma of the mean: 0.0007
  CHECK(var == doctest::Approx(1.0).epsilon(0.005));
  CHECK(sum4 / n == doctest::Approx(3.0).epsilon(0.02));  // kurtosis of a normal
  CHECK(beyond1 / double(n) == doctest::Approx(2 * normalCdf(-1)).epsilon(0.01));
  CHECK(beyond2 / double(n) == doctest::Approx(2 * normalCdf(-2)).epsilon(0.02));
  CHECK(beyond3 / double(n) == doctest::Approx(2 * normalCdf(-3)).epsilon(0.06));
  CHECK(tail / double(n) == doctest::Approx(2 * normalCdf(-3.442619855899)).epsilon(0.1));
  CHECK(negativeTail > tail / 2 - 120);  // both tails
  CHECK(negativeTail < tail / 2 + 120);
  // Kolmogorov-Smirnov against the normal distribution function (critical value at 1 %: 0.00115)
  std::sort(v.begin(), v.end());
  double ks = 0;
  for (int i = 0; i < n; i += 7) ks = std::max(ks, std::abs(normalCdf(v[static_cast<size_t>(i)]) - (i + 0.5) / n));
  CHECK(ks < 0.00115);
  CHECK(v.front() < -4.5);
  CHECK(v.back() > 4.5);
}

TEST_CASE("normal noise: the same seed gives the same samples, another seed others") {
  NormalNoise a(7), b(7), c(8), zero(0);
  int same = 0, other = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = a(), y = b(), z = c();
    same += x == y;
    other += x == z;
    CHECK(std::isfinite(zero()));
  }
  CHECK(same == 1000);
  CHECK(other == 0);
  const double u = a.uniform();
  CHECK(u > 0);
  CHECK(u <= 1);
}
