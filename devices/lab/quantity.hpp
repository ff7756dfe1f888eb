#pragma once
// Quantities in device-block property text ("0.8mm", "240s", "2min"), to SI; and measured values
// as text rounded to what they mean (the report does not print 2415410.863804 cells/ml).
#include <string>
#include <string_view>

#include "devices/common/units.hpp"

namespace labseq::lab {

// Parses the first word of text as a quantity of dimension `want` (any unit of the table; a plain
// number only where none is wanted, or 0). On failure `why` names the word and says why.
bool parseQuantity(std::string_view text, units::Dimension want, double& out, std::string& why);

// `value` with `decimals` digits after the point, never "-0.0" (formatFixed(-1.28156, 1) == "-1.3").
std::string formatFixed(double value, int decimals);
// `value` with `digits` significant digits; from 10^5 on as a power of ten (UTF-8):
// formatSignificant(2415410.863804, 3) == "2.42 × 10⁶", formatSignificant(93.2718, 3) == "93.3".
std::string formatSignificant(double value, int digits);

}  // namespace labseq::lab
