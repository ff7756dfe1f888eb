#include "devices/lab/quantity.hpp"

#include <cmath>
#include <cstdlib>
#include <numbers>

namespace labseq::lab {

bool parseQuantity(std::string_view text, Unit unit, double& out, std::string& why) {
  std::string s(text.substr(0, text.find_first_of(" \t")));
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str()) {
    why = "'" + s + "' is not a number";
    return false;
  }
  const std::string u(end);
  struct Scale {
    const char* name;
    Unit unit;
    double factor;
  };
  static const Scale scales[] = {{"m", Unit::Length, 1.0},   {"cm", Unit::Length, 0.01},  {"mm", Unit::Length, 0.001},
                                 {"s", Unit::Time, 1.0},     {"ms", Unit::Time, 0.001},   {"min", Unit::Time, 60.0},
                                 {"deg", Unit::Angle, std::numbers::pi / 180}, {"rad", Unit::Angle, 1.0},
                                 {"N", Unit::Force, 1.0},    {"", Unit::Plain, 1.0}};
  for (const Scale& sc : scales)
    if (u == sc.name) {
      if (sc.unit != unit && !(v == 0 && u.empty())) {
        why = "'" + s + "' has the wrong unit";
        return false;
      }
      out = v * sc.factor;
      return true;
    }
  why = "'" + s + "': unknown unit '" + u + "'";
  return false;
}

}  // namespace labseq::lab
