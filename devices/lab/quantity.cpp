#include "devices/lab/quantity.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace labseq::lab {

bool parseQuantity(std::string_view text, units::Dimension want, double& out, std::string& why) {
  const std::string_view word = text.substr(0, text.find_first_of(" \t"));
  if (units::parse(word, want, units::Plain::ZeroFits, out, why)) return true;
  why = "'" + std::string(word) + "': " + why;
  return false;
}

std::string formatFixed(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  double r = std::round(value * scale) / scale;
  if (r == 0) r = 0;  // drops the sign of -0
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, r);
  return buf;
}

std::string formatSignificant(double value, int digits) {
  if (value == 0 || !std::isfinite(value)) return formatFixed(value, 0);
  int exponent = static_cast<int>(std::floor(std::log10(std::abs(value))));
  // rounding may carry into the next power of ten (99.96 to 3 digits is 100)
  const double rounded = std::round(value / std::pow(10.0, exponent - digits + 1)) * std::pow(10.0, exponent - digits + 1);
  exponent = static_cast<int>(std::floor(std::log10(std::abs(rounded))));
  if (exponent < 5) return formatFixed(rounded, std::max(0, digits - 1 - exponent));
  static const char* const kSuperscript[] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  std::string power;
  for (int e = exponent; e > 0; e /= 10) power = kSuperscript[e % 10] + power;
  return formatFixed(rounded / std::pow(10.0, exponent), digits - 1) + " × 10" + power;
}

}  // namespace labseq::lab
