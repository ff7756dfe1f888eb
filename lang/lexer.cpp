// The lexer's out-of-line parts: numbers (not every token is one) and every diagnostic, so that
// the automaton in lexer.re, inlined into the parser, holds no string building.
#include "lang/lexer.hpp"

#include <charconv>
#include <cmath>
#include <string>

#include "devices/common/units.hpp"
#include "lang/diagnostics.hpp"

namespace labseq::lang {

Lexer::Lexer(const SourceFile& file, uint32_t fileIndex, Diagnostics& diags)
    : cursor_(file.begin()), limit_(file.end()), lineStart_(file.begin()), fileIndex_(fileIndex), diags_(diags) {}

int Lexer::tooDeep(const Loc& loc) {
  if (nestingReportedLine_ != line_)  // once a line: the rest of the line is the same problem
    diags_.error(loc, "E-nesting", "nesting deeper than " + std::to_string(kMaxNesting) + " levels");
  nestingReportedLine_ = line_;
  invalidPending_ = true;
  return Tok::INVALID;
}

void Lexer::reportNul(const char* at) { diags_.error(here(at), "E-char", "NUL byte in the script"); }

void Lexer::checkString(const Loc& loc, std::string_view text) {
  if (printableLine(text) != text && text.find('\t') == std::string_view::npos)
    diags_.error(loc, "E-utf8", "string is not valid UTF-8 text");
}

void Lexer::reportUnterminated(const Loc& loc) {
  diags_.error(loc, "E-string", "unterminated string: a string ends on its own line with \"");
}

void Lexer::reportUnexpected(const char* at) {
  auto c = static_cast<unsigned char>(*at);
  std::string shown = c >= 0x20 && c < 0x7f ? std::string("'") + static_cast<char>(c) + "'" : printableLine(std::string_view(at, 1));
  diags_.error(here(at), c >= 0x80 ? "E-utf8" : "E-char",
               c >= 0x80 ? "non-ASCII byte " + shown + " outside a string or comment" : "unexpected character " + shown);
}

namespace {

// Exact powers of ten as doubles (10^22 is the largest one a double holds exactly).
constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

}  // namespace

// re2c matched `number [A-Za-z]*`. One pass reads the sign and digits; the common number (at most
// 15 digits, no exponent) is then exact: the digits are an exact integer m and 10^k is exact, so
// m / 10^k is one correctly rounded division, the same double std::from_chars gives (Clinger's
// fast path). Anything else goes to std::from_chars.
int Lexer::number(const char* start, SemValue& q) {
  const char* p = start;
  bool negative = *p == '-';
  if (*p == '-' || *p == '+') ++p;
  uint64_t mantissa = 0;
  int digits = 0, fraction = 0;
  bool dot = false;
  for (; p < cursor_; ++p) {
    if (*p >= '0' && *p <= '9') {
      mantissa = mantissa * 10 + static_cast<uint64_t>(*p - '0');
      ++digits;
      fraction += dot;
    } else if (*p == '.') {
      dot = true;  // the pattern allows one
    } else {
      break;
    }
  }
  const char* unitStart = p;
  // An exponent's 'e' belongs to the number, not to the unit.
  bool exponent = false;
  if (unitStart < cursor_ && (*unitStart == 'e' || *unitStart == 'E') && unitStart + 1 < cursor_ &&
      (unitStart[1] == '-' || unitStart[1] == '+' || (unitStart[1] >= '0' && unitStart[1] <= '9'))) {
    exponent = true;
    unitStart += 2;
    while (unitStart < cursor_ && *unitStart >= '0' && *unitStart <= '9') ++unitStart;
  }
  double value = 0;
  q.number = 0;
  q.dim = Dimension::None;
  q.plainZero = false;
  if (!exponent && digits > 0 && digits <= 15) {
    value = static_cast<double>(mantissa) / kPow10[fraction];
    if (negative) value = -value;
  } else {
    const char* numStart = (*start == '+') ? start + 1 : start;
    auto [end, ec] = std::from_chars(numStart, unitStart, value);
    if (ec != std::errc() || end != unitStart || !std::isfinite(value)) {
      diags_.error(here(start), "E-number", "'" + printableLine(std::string_view(start, static_cast<std::size_t>(cursor_ - start))) + "' is not a valid number");
      q.plainZero = true;  // reported: accepted wherever it stands, so it is not reported again
      return Tok::QUANTITY;
    }
  }
  std::string_view suffix(unitStart, static_cast<std::size_t>(cursor_ - unitStart));
  if (suffix.empty()) {
    q.number = value;
    q.plainZero = value == 0.0;
  } else if (const units::Unit* unit = units::find(suffix)) {
    q.number = value * unit->toSI;
    q.dim = unit->dim;
  } else {
    diags_.error(here(start), "E-unit",
                 "unknown unit '" + printableLine(suffix) + "' (known: " + std::string(units::knownSuffixes()) + ")");
    q.plainZero = true;  // reported: not reported again as a unit mismatch
  }
  return Tok::QUANTITY;
}

}  // namespace labseq::lang
