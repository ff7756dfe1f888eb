// The one units table and the one quantity reader (devices/common/units.hpp).
#include <doctest/doctest.h>

#include <numbers>
#include <set>
#include <string>

#include "devices/common/units.hpp"

using namespace labseq::units;

namespace {

struct Parsed {
  bool ok = false;
  double value = 0;
  std::string why;
};

Parsed read(std::string_view token, Dimension want, Plain plain = Plain::Refused) {
  Parsed p;
  p.ok = parse(token, want, plain, p.value, p.why);
  if (p.ok) CHECK(p.why.empty());
  return p;
}

}  // namespace

TEST_CASE("the table: every unit with its dimension and factor to SI") {
  struct Row {
    const char* suffix;
    Dimension dim;
    double toSI;
  };
  const Row rows[] = {
      {"m", Dimension::Length, 1.0},      {"cm", Dimension::Length, 0.01},
      {"mm", Dimension::Length, 0.001},   {"deg", Dimension::Angle, std::numbers::pi / 180},
      {"rad", Dimension::Angle, 1.0},     {"s", Dimension::Time, 1.0},
      {"ms", Dimension::Time, 0.001},     {"min", Dimension::Time, 60.0},
      {"N", Dimension::Force, 1.0},       {"Nm", Dimension::Torque, 1.0},
  };
  CHECK(std::size(kUnits) == std::size(rows));
  for (const Row& r : rows) {
    CAPTURE(r.suffix);
    const Unit* u = find(r.suffix);
    REQUIRE(u != nullptr);
    CHECK(u->suffix == r.suffix);
    CHECK(u->dim == r.dim);
    CHECK(u->toSI == r.toSI);
  }
  // Every dimension but None has a unit, and SI's own unit among them.
  std::set<Dimension> dims, withSI;
  for (const Unit& u : kUnits) {
    dims.insert(u.dim);
    if (u.toSI == 1.0) withSI.insert(u.dim);
  }
  CHECK(dims == std::set<Dimension>{Dimension::Length, Dimension::Angle, Dimension::Time, Dimension::Force, Dimension::Torque});
  CHECK(withSI == dims);
}

TEST_CASE("find is exact and case-sensitive") {
  for (const char* s : {"", "M", "MM", "km", "n", "nm", "NM", "Deg", "sec", "h", "um", "mmm", "m ", " m"}) {
    CAPTURE(s);
    CHECK(find(s) == nullptr);
  }
  static_assert(find("mm") == &kUnits[2], "the lookup is a constant expression");
}

TEST_CASE("dimension names and the known suffixes") {
  CHECK(std::string(dimensionName(Dimension::None)) == "number");
  CHECK(std::string(dimensionName(Dimension::Length)) == "length");
  CHECK(std::string(dimensionName(Dimension::Angle)) == "angle");
  CHECK(std::string(dimensionName(Dimension::Time)) == "time");
  CHECK(std::string(dimensionName(Dimension::Force)) == "force");
  CHECK(std::string(dimensionName(Dimension::Torque)) == "torque");
  CHECK(knownSuffixes() == "m cm mm deg rad s ms min N Nm");
}

TEST_CASE("good tokens: every unit, to SI") {
  for (const Unit& u : kUnits) {
    CAPTURE(u.suffix);
    const Parsed p = read("2.5" + std::string(u.suffix), u.dim);
    REQUIRE(p.ok);
    CHECK(p.value == 2.5 * u.toSI);
  }
  CHECK(read("12.5mm", Dimension::Length).value == doctest::Approx(0.0125));
  CHECK(read("90deg", Dimension::Angle).value == doctest::Approx(std::numbers::pi / 2));
  CHECK(read("2min", Dimension::Time).value == 120.0);
  CHECK(read("250ms", Dimension::Time).value == doctest::Approx(0.25));
  CHECK(read("3Nm", Dimension::Torque).value == 3.0);
}

TEST_CASE("signs, points and exponents") {
  CHECK(read("-5N", Dimension::Force).value == -5.0);
  CHECK(read("+5N", Dimension::Force).value == 5.0);
  CHECK(read("-0.5mm", Dimension::Length).value == doctest::Approx(-0.0005));
  CHECK(read(".5s", Dimension::Time).value == 0.5);
  CHECK(read("7.s", Dimension::Time).value == 7.0);
  CHECK(read("1.2e-3m", Dimension::Length).value == doctest::Approx(1.2e-3));
  CHECK(read("1E2mm", Dimension::Length).value == doctest::Approx(0.1));
  CHECK(read("2.5e+2N", Dimension::Force).value == 250.0);
  CHECK(read("-1e1", Dimension::None).value == -10.0);
  CHECK(read("5e", Dimension::None).why == "unknown unit 'e' (known: m cm mm deg rad s ms min N Nm)");
  CHECK(read("+-5N", Dimension::Force).why == "not a number");
  CHECK(read("--5N", Dimension::Force).why == "not a number");
  CHECK(read("+", Dimension::None).why == "not a number");
  CHECK(read("-", Dimension::None).why == "not a number");
}

TEST_CASE("plain numbers follow the format's rule") {
  CHECK(read("42", Dimension::None).value == 42.0);  // wanted plain: always fine
  CHECK(read("42", Dimension::None, Plain::ZeroFits).value == 42.0);
  CHECK(read("1.5", Dimension::Length, Plain::InSI).value == 1.5);   // the map: metres
  CHECK(read("1.5", Dimension::Angle, Plain::InSI).value == 1.5);    // radians
  CHECK(read("0", Dimension::Time, Plain::ZeroFits).value == 0.0);
  CHECK(read("-0", Dimension::Time, Plain::ZeroFits).ok);
  CHECK(read("240", Dimension::Time, Plain::ZeroFits).why == "needs a unit: a time is wanted (s ms min)");
  CHECK(read("0", Dimension::Length, Plain::Refused).why == "needs a unit: a length is wanted (m cm mm)");
  CHECK(read("5", Dimension::Angle).why == "needs a unit: an angle is wanted (deg rad)");
}

TEST_CASE("errors say why") {
  CHECK(read("", Dimension::Length).why == "not a number");
  CHECK(read("mm", Dimension::Length).why == "not a number");
  CHECK(read("abc", Dimension::None).why == "not a number");
  CHECK(read("5km", Dimension::Length).why == "unknown unit 'km' (known: m cm mm deg rad s ms min N Nm)");
  CHECK(read("5MM", Dimension::Length).why == "unknown unit 'MM' (known: m cm mm deg rad s ms min N Nm)");
  CHECK(read("5mm", Dimension::Time).why == "a length where a time is wanted");
  CHECK(read("5N", Dimension::Torque).why == "a force where a torque is wanted");
  CHECK(read("5deg", Dimension::Length).why == "an angle where a length is wanted");
  CHECK(read("5mm", Dimension::None).why == "a length where a plain number is wanted");
  CHECK(read("0mm", Dimension::Time, Plain::ZeroFits).why == "a length where a time is wanted");  // only a plain 0 fits
  // Trailing garbage: the whole token must be the quantity.
  CHECK(read("5mm3", Dimension::Length).why == "unexpected 'mm3' after the number");
  CHECK(read("1.2.3mm", Dimension::Length).why == "unexpected '.3mm' after the number");
  CHECK(read("5 mm", Dimension::Length).why == "unexpected ' mm' after the number");
  CHECK(read("5mm,", Dimension::Length).why == "unexpected 'mm,' after the number");
  CHECK(read(" 5mm", Dimension::Length).why == "not a number");
  CHECK(read("0x10", Dimension::None).why == "unexpected 'x10' after the number");
  // Not finite, or out of a double's range.
  CHECK(read("inf", Dimension::None).why == "not a finite number");
  CHECK(read("-infmm", Dimension::Length).why == "not a finite number");
  CHECK(read("nan", Dimension::None).why == "not a finite number");
  CHECK(read("1e999m", Dimension::Length).why == "out of the range of a double");
  // A failed read leaves `out` alone.
  double out = 7;
  std::string why;
  CHECK_FALSE(parse("5km", Dimension::Length, Plain::Refused, out, why));
  CHECK(out == 7);
}
