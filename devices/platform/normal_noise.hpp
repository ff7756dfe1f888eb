// Standard normal samples for the simulated sensors' per-beam noise: Marsaglia and Tsang's
// ziggurat (128 layers) with Doornik's correction (the layer index and the sample's value come
// from different bits, "An Improved Ziggurat Method to Generate Normal Random Samples", 2005) on
// xorshift64*. Exact normal distribution; about 98.8 % of the samples cost one draw, a multiply
// and a compare, where Box-Muller costs a log, a square root and a sine and cosine per pair.
// Deterministic per seed, allocation-free; the tables are built once per process.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace labseq::platform {

class NormalNoise {
 public:
  explicit NormalNoise(uint64_t seed) : state_(seed == 0 ? 0x9E3779B97F4A7C15ULL : seed) {}

  // One standard normal sample.
  double operator()() {
    const Tables& z = tables();
    for (;;) {
      const uint64_t bits = next();
      const double u = 2.0 * unit(bits) - 1.0;  // (-1, 1]
      const unsigned i = static_cast<unsigned>(bits & 0x7F);  // bits the value does not use
      if (std::abs(u) < z.ratio[i]) return u * z.x[i];  // inside the layer's rectangle
      if (i == 0) return tail(u < 0);
      const double x = u * z.x[i];  // in the wedge: accept under the density
      const double f0 = std::exp(-0.5 * (z.x[i] * z.x[i] - x * x));
      const double f1 = std::exp(-0.5 * (z.x[i + 1] * z.x[i + 1] - x * x));
      if (f1 + unit(next()) * (f0 - f1) < 1.0) return x;
    }
  }

  // Uniform in (0, 1].
  double uniform() { return unit(next()); }

 private:
  static constexpr int kLayers = 128;
  static constexpr double kR = 3.442619855899;        // where the tail starts
  static constexpr double kV = 9.91256303526217e-3;   // each layer's area

  struct Tables {
    std::array<double, kLayers + 1> x{};  // layer edges, x[0] = V / f(R) (the base layer), x[1] = R, x[128] = 0
    std::array<double, kLayers> ratio{};  // x[i + 1] / x[i]
  };
  static const Tables& tables() {
    static const Tables t = [] {
      Tables z;
      double f = std::exp(-0.5 * kR * kR);
      z.x[0] = kV / f;
      z.x[1] = kR;
      z.x[kLayers] = 0;
      for (int i = 2; i < kLayers; ++i) {
        z.x[static_cast<size_t>(i)] = std::sqrt(-2 * std::log(kV / z.x[static_cast<size_t>(i - 1)] + f));
        f = std::exp(-0.5 * z.x[static_cast<size_t>(i)] * z.x[static_cast<size_t>(i)]);
      }
      for (size_t i = 0; i < kLayers; ++i) z.ratio[i] = z.x[i + 1] / z.x[i];
      return z;
    }();
    return t;
  }

  // Beyond R (Marsaglia's tail method).
  double tail(bool negative) {
    double x = 0, y = 0;
    do {
      x = std::log(uniform()) / kR;
      y = std::log(uniform());
    } while (-2 * y < x * x);
    return negative ? x - kR : kR - x;
  }

  uint64_t next() {  // xorshift64*
    state_ ^= state_ >> 12;
    state_ ^= state_ << 25;
    state_ ^= state_ >> 27;
    return state_ * 0x2545F4914F6CDD1DULL;
  }
  static double unit(uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53 + 0x1.0p-54; }

  uint64_t state_;  // never 0
};

}  // namespace labseq::platform
