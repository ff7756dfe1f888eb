// The lexer's out-of-line parts: numbers (not every token is one) and every diagnostic, so that
// the automaton in lexer.re, inlined into the parser, holds no string building.
#include "lang/lexer.hpp"

#include <charconv>
#include <cmath>
#include <string>

#include "devices/common/units.hpp"
#include "lang/diagnostics.hpp"

namespace labseq::lang {

Lexer::Lexer(const SourceFile& file, uint32_t fileIndex, Diagnostics& diags, const AstBuilder* blocks)
    : cursor_(file.begin()), limit_(file.end()), lineStart_(file.begin()), fileIndex_(fileIndex), diags_(diags), blocks_(blocks) {}

int Lexer::unclosedBlock(const char* resume, Loc& loc) {
  const ast::Name& name = blocks_->openBlockName();
  std::string block = std::string(blocks_->openBlockKind()) + (name.text.empty() ? "" : " '" + printableLine(name.text) + "'");
  auto& d = diags_.add(Severity::Error, loc, "E-syntax",
                       block + " (opened at line " + std::to_string(name.loc.line) + ") is missing its 'end' " +
                           (resume ? "before this line" : "at the end of the file"));
  d.notes.push_back({name.loc, block + " opens here"});
  if (resume) cursor_ = resume;
  lastWasNewline_ = true;  // the word read again starts its line
  return Tok::UNCLOSED;
}

int Lexer::tooDeep(const Loc& loc) {
  if (nestingReportedLine_ != line_)  // once a line: the rest of the line is the same problem
    diags_.error(loc, "E-nesting", "nesting deeper than " + std::to_string(kMaxNesting) + " levels");
  nestingReportedLine_ = line_;
  invalidPending_ = true;
  return Tok::INVALID;
}

void Lexer::reportNul(const char* at) { diags_.error(here(at), "E-char", "NUL byte in the script"); }

void Lexer::checkString(const Loc& loc, std::string_view text) {
  if (firstUnprintable(text) != std::string_view::npos)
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
  if (suffix.empty() && (*cursor_ == ' ' || *cursor_ == '\t')) {
    const char* next = cursor_ + 1;
    while (*next == ' ' || *next == '\t') ++next;
    if ((*next >= 'a' && *next <= 'z') || (*next >= 'A' && *next <= 'Z')) suffix = spacedUnit(start, next);
  }
  if (suffix.empty()) {
    q.number = value;
    q.plainZero = value == 0.0;
  } else if (const units::Unit* unit = units::find(suffix)) {
    q.number = value * unit->toSI;
    q.dim = unit->dim;
  } else {
    diags_.error(here(start), "E-unit", unknownUnit(std::string_view(start, static_cast<std::size_t>(unitStart - start)), value, suffix));
    q.plainZero = true;  // reported: not reported again as a unit mismatch
  }
  return Tok::QUANTITY;
}

// `-300 mm`: a plain number, blanks and a word (at `word`) that is a unit. Reported once, and read as the quantity
// meant (the unit word is consumed), so that nothing follows from it. Returns the unit, if so.
std::string_view Lexer::spacedUnit(const char* start, const char* word) {
  const char* p = word;
  while ((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z')) ++p;
  std::string_view unit(word, static_cast<std::size_t>(p - word));
  bool identChar = (*p >= '0' && *p <= '9') || *p == '_';
  if (unit.empty() || identChar || !units::find(unit)) return {};
  std::string number(start, static_cast<std::size_t>(cursor_ - start));
  cursor_ = p;
  diags_.error(here(start), "E-unit", "no space between the number and its unit: write " + number + std::string(unit));
  return unit;
}

// An unknown unit, with the spelling to use where the mistake is a common one.
std::string Lexer::unknownUnit(std::string_view number, double value, std::string_view suffix) {
  std::string shown = "unknown unit '" + printableLine(suffix) + "'";
  if (suffix == "\u00b0" || suffix == "\u00ba") return shown + ": write " + std::string(number) + "deg";
  if (suffix == "\u00b5m" || suffix == "\u03bcm") {
    char mm[32];
    auto end = std::to_chars(mm, mm + sizeof mm, value / 1000).ptr;
    return shown + ": write " + std::string(mm, end) + "mm";
  }
  return shown + " (known: " + std::string(units::knownSuffixes()) + ")";
}

}  // namespace labseq::lang
