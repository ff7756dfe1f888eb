#pragma once
// Quantities in device-block property text ("0.8mm", "240s", "2min"), to SI.
#include <string>
#include <string_view>

#include "devices/common/units.hpp"

namespace labseq::lab {

// Parses the first word of text as a quantity of dimension `want` (any unit of the table; a plain
// number only where none is wanted, or 0). On failure `why` names the word and says why.
bool parseQuantity(std::string_view text, units::Dimension want, double& out, std::string& why);

}  // namespace labseq::lab
