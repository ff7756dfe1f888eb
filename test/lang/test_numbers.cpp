// The lexer reads the common decimal numbers without std::from_chars (a fast path); every value
// it gives must be the very double std::from_chars gives, units applied as before.
#include <doctest/doctest.h>

#include <charconv>
#include <cstring>
#include <random>
#include <string>

#include "lang/diagnostics.hpp"
#include "lang/lexer.hpp"

using namespace labseq::lang;

namespace {

// Lexes `text` (one number token) and returns its value in SI units.
double lexNumber(const std::string& text, Dimension* dim = nullptr) {
  SourceFile file("n.seq", text);
  Diagnostics diags;
  Lexer lexer(file, 0, diags);
  SemValue v{};
  Loc loc;
  REQUIRE(lexer.next(v, loc) == Parser::token::QUANTITY);
  REQUIRE(diags.errorCount() == 0);
  if (dim) *dim = v.dim;
  return v.number;
}

double reference(const std::string& digits) {
  double v = 0;
  const char* begin = digits.data() + (digits[0] == '+' ? 1 : 0);
  auto [end, ec] = std::from_chars(begin, digits.data() + digits.size(), v);
  REQUIRE(ec == std::errc());
  REQUIRE(end == digits.data() + digits.size());
  return v;
}

}  // namespace

TEST_CASE("decimal numbers are the doubles std::from_chars gives, bit for bit") {
  std::mt19937_64 rng(20261212);
  for (int i = 0; i < 20000; ++i) {
    // Up to 17 digits (past the fast path's 15), a dot anywhere or none, a sign or none.
    int digits = 1 + static_cast<int>(rng() % 17);
    std::string s;
    if (rng() % 4 == 0) s += (rng() % 2) ? '-' : '+';
    int dotAt = static_cast<int>(rng() % static_cast<uint64_t>(digits + 2)) - 1;  // -1: none
    for (int d = 0; d < digits; ++d) {
      if (d == dotAt) s += '.';
      s += static_cast<char>('0' + rng() % 10);
    }
    if (dotAt == digits) s += '.';
    CAPTURE(s);
    double got = lexNumber(s);
    double want = reference(s);
    CHECK(std::memcmp(&got, &want, sizeof got) == 0);
  }
}

TEST_CASE("exponents, units and signs around the fast path") {
  Dimension dim = Dimension::None;
  CHECK(lexNumber("120mm", &dim) == doctest::Approx(0.12));
  CHECK(dim == Dimension::Length);
  CHECK(lexNumber("1e-3") == 1e-3);
  CHECK(lexNumber("2.5e2N", &dim) == 250.0);
  CHECK(dim == Dimension::Force);
  CHECK(lexNumber("-0.5") == -0.5);
  CHECK(lexNumber(".25") == 0.25);
  CHECK(lexNumber("7.") == 7.0);
  CHECK(lexNumber("0.1") == 0.1);  // not exact in binary: the nearest double, as from_chars
  CHECK(lexNumber("123456789012345678") == 123456789012345678.0);
}
