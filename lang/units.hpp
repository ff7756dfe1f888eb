#pragma once
// Physical dimensions of script quantities and the units that may be written for them.
#include <cstdint>
#include <optional>
#include <string_view>

namespace labseq::lang {

enum class Dimension : uint8_t { None, Length, Angle, Time, Force, Torque };

struct Unit {
  Dimension dim;
  double toSI;  // multiply the written number by this
};

// m cm mm | deg rad | s ms | N | Nm. Returns nullopt for anything else.
std::optional<Unit> unitFromSuffix(std::string_view suffix);
const char* dimensionName(Dimension d);

}  // namespace labseq::lang
