#pragma once
// Quantities in device-block property text ("0.8mm", "240s", "5deg"), to SI.
#include <string>
#include <string_view>

namespace labseq::lab {

enum class Unit { Length, Time, Angle, Force, Plain };

// Parses the first word of text as a number with a unit of the given kind.
bool parseQuantity(std::string_view text, Unit unit, double& out, std::string& why);

}  // namespace labseq::lab
