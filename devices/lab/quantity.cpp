#include "devices/lab/quantity.hpp"

namespace labseq::lab {

bool parseQuantity(std::string_view text, units::Dimension want, double& out, std::string& why) {
  const std::string_view word = text.substr(0, text.find_first_of(" \t"));
  if (units::parse(word, want, units::Plain::ZeroFits, out, why)) return true;
  why = "'" + std::string(word) + "': " + why;
  return false;
}

}  // namespace labseq::lab
