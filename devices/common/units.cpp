#include "devices/common/units.hpp"

#include <charconv>
#include <cmath>

namespace labseq::units {

namespace {

std::string withArticle(Dimension d) {
  if (d == Dimension::None) return "a plain number";
  return std::string(d == Dimension::Angle ? "an " : "a ") + dimensionName(d);
}

// The suffixes of one dimension: "m cm mm".
std::string suffixesOf(Dimension d) {
  std::string out;
  for (const Unit& u : kUnits)
    if (u.dim == d) out += (out.empty() ? "" : " ") + std::string(u.suffix);
  return out;
}

std::string joinSuffixes() {
  std::string out;
  for (const Unit& u : kUnits) out += (out.empty() ? "" : " ") + std::string(u.suffix);
  return out;
}

bool isLetter(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

}  // namespace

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

std::string_view knownSuffixes() {
  static const std::string all = joinSuffixes();
  return all;
}

bool parse(std::string_view token, Dimension want, Plain plain, double& out, std::string& why) {
  const char* begin = token.data();
  const char* const end = token.data() + token.size();
  if (begin != end && *begin == '+' && begin + 1 != end && begin[1] != '-') ++begin;  // from_chars reads no '+'
  double value = 0;
  const auto [numberEnd, ec] = std::from_chars(begin, end, value);
  if (ec == std::errc::invalid_argument) {
    why = "not a number";
    return false;
  }
  if (ec == std::errc::result_out_of_range) {  // 1e999, 1e-999
    why = "out of the range of a double";
    return false;
  }
  if (!std::isfinite(value)) {  // inf, nan
    why = "not a finite number";
    return false;
  }
  const std::string_view suffix(numberEnd, static_cast<std::size_t>(end - numberEnd));
  if (suffix.empty()) {
    if (want != Dimension::None && plain != Plain::InSI && !(plain == Plain::ZeroFits && value == 0)) {
      why = "needs a unit: " + withArticle(want) + " is wanted (" + suffixesOf(want) + ")";
      return false;
    }
    out = value;
    return true;
  }
  for (char c : suffix)
    if (!isLetter(c)) {
      why = "unexpected '" + std::string(suffix) + "' after the number";
      return false;
    }
  const Unit* unit = find(suffix);
  if (unit == nullptr) {
    why = "unknown unit '" + std::string(suffix) + "' (known: " + std::string(knownSuffixes()) + ")";
    return false;
  }
  if (unit->dim != want) {
    why = withArticle(unit->dim) + " where " + withArticle(want) + " is wanted";
    return false;
  }
  out = value * unit->toSI;
  return true;
}

}  // namespace labseq::units
