#pragma once
// The one table of units and the one reader of a quantity token ("12.5mm"), shared by every text
// format of labseq: .seq quantities, device-block properties, the lab map, the vision lab data and
// the host's textual arguments. Each format keeps its own rule for a plain number (Plain below).
#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>

namespace labseq::units {

enum class Dimension : uint8_t { None, Length, Angle, Time, Force, Torque };

struct Unit {
  std::string_view suffix;  // written directly after the number: "mm"
  Dimension dim;
  double toSI;              // multiply the written number by this
};

inline constexpr Unit kUnits[] = {
    {"m", Dimension::Length, 1.0},
    {"cm", Dimension::Length, 1e-2},
    {"mm", Dimension::Length, 1e-3},
    {"deg", Dimension::Angle, std::numbers::pi / 180.0},
    {"rad", Dimension::Angle, 1.0},
    {"s", Dimension::Time, 1.0},
    {"ms", Dimension::Time, 1e-3},
    {"min", Dimension::Time, 60.0},
    {"N", Dimension::Force, 1.0},
    {"Nm", Dimension::Torque, 1.0},
};

// The unit written as `suffix`, or nullptr. The lexer calls it for every quantity with a unit: the
// loop is unrolled into compares with the constant suffixes (a length test, then a few bytes),
// no string compare call and no allocation.
static_assert(std::size(kUnits) <= 16, "find() unrolls its loop 16 times");
constexpr const Unit* find(std::string_view suffix) {
#pragma GCC unroll 16
  for (const Unit& u : kUnits)
    if (u.suffix == suffix) return &u;
  return nullptr;
}

// "length", "angle", ...; "number" for Dimension::None.
const char* dimensionName(Dimension d);

// The suffixes, in table order, separated by blanks: "m cm mm deg rad s ms min N Nm".
std::string_view knownSuffixes();

// What a number written without a unit means where a dimension is wanted (where none is wanted,
// a plain number is always what is asked for).
enum class Plain : uint8_t {
  Refused,   // a unit is required (vision lab data)
  ZeroFits,  // only 0, which fits every dimension (.seq quantities, device blocks, host arguments)
  InSI,      // the number is in SI units: metres, radians (the lab map)
};

// Reads the whole of `token` as a number (an optional sign, digits with an optional point, an
// optional exponent) followed directly by a unit of dimension `want`, or by nothing. Stores the
// value in SI units in `out` and returns true; otherwise says why in `why` (without the token:
// the caller names it and where it stands), e.g. "unknown unit 'km' (known: ...)", "a time where
// a length is wanted", "needs a unit: a length is wanted (m cm mm)".
bool parse(std::string_view token, Dimension want, Plain plain, double& out, std::string& why);

}  // namespace labseq::units
