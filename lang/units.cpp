#include "lang/units.hpp"

#include <numbers>

namespace labseq::lang {

std::optional<Unit> unitFromSuffix(std::string_view s) {
  if (s == "m") return Unit{Dimension::Length, 1.0};
  if (s == "cm") return Unit{Dimension::Length, 1e-2};
  if (s == "mm") return Unit{Dimension::Length, 1e-3};
  if (s == "deg") return Unit{Dimension::Angle, std::numbers::pi / 180.0};
  if (s == "rad") return Unit{Dimension::Angle, 1.0};
  if (s == "s") return Unit{Dimension::Time, 1.0};
  if (s == "ms") return Unit{Dimension::Time, 1e-3};
  if (s == "N") return Unit{Dimension::Force, 1.0};
  if (s == "Nm") return Unit{Dimension::Torque, 1.0};
  return std::nullopt;
}

const char* dimensionName(Dimension d) {
  switch (d) {
    case Dimension::None: return "number";
    case Dimension::Length: return "length";
    case Dimension::Angle: return "angle";
    case Dimension::Time: return "time";
    case Dimension::Force: return "force";
    case Dimension::Torque: return "torque";
  }
  return "number";
}

}  // namespace labseq::lang
