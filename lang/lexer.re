// re2c lexer for .seq files. The buffer ends with a NUL sentinel (SourceFile guarantees it);
// a NUL before the end is an error, not the end of input.
#include "lang/lexer.hpp"

#include <charconv>
#include <cmath>
#include <string>

#include "lang/diagnostics.hpp"

namespace labseq::lang {

Lexer::Lexer(const SourceFile& file, uint32_t fileIndex, Diagnostics& diags)
    : cursor_(file.begin()), limit_(file.end()), lineStart_(file.begin()), fileIndex_(fileIndex), diags_(diags) {}

Loc Lexer::here(const char* tokenStart) const {
  return Loc{fileIndex_, line_, static_cast<uint32_t>(tokenStart - lineStart_ + 1),
             static_cast<uint32_t>(cursor_ - tokenStart)};
}

int Lexer::open(int kind, const Loc& loc) {
  if (++nesting_ > kMaxNesting) {
    if (nestingReportedLine_ != line_)  // once a line: the rest of the line is the same problem
      diags_.error(loc, "E-nesting", "nesting deeper than " + std::to_string(kMaxNesting) + " levels");
    nestingReportedLine_ = line_;
    invalidPending_ = true;
    return Tok::INVALID;
  }
  return kind;
}

int Lexer::close(int kind) {
  if (nesting_ > 0) --nesting_;
  return kind;
}

namespace {

// Exact powers of ten as doubles (10^22 is the largest one a double holds exactly).
constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// The common number, `[-+]digits[.digits]` with at most 15 digits, without std::from_chars:
// the digits are an exact integer m and 10^k is exact, so m / 10^k is one correctly rounded
// division, the same double from_chars gives (Clinger's fast path). False for anything else.
bool fastDecimal(const char* p, const char* end, double& out) {
  bool negative = *p == '-';
  if (*p == '-' || *p == '+') ++p;
  uint64_t mantissa = 0;
  int digits = 0, fraction = 0;
  bool dot = false;
  for (; p < end; ++p) {
    if (*p >= '0' && *p <= '9') {
      mantissa = mantissa * 10 + static_cast<uint64_t>(*p - '0');
      ++digits;
      fraction += dot;
    } else if (*p == '.' && !dot) {
      dot = true;
    } else {
      return false;
    }
  }
  if (digits == 0 || digits > 15) return false;
  double v = static_cast<double>(mantissa) / kPow10[fraction];
  out = negative ? -v : v;
  return true;
}

}  // namespace

int Lexer::number(const char* start, SemValue& q) {
  const char* unitStart = start;
  while (unitStart < cursor_ && !((*unitStart >= 'A' && *unitStart <= 'Z') || (*unitStart >= 'a' && *unitStart <= 'z'))) ++unitStart;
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
  if (exponent || !fastDecimal(start, unitStart, value)) {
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
  } else if (auto unit = unitFromSuffix(suffix)) {
    q.number = value * unit->toSI;
    q.dim = unit->dim;
  } else {
    diags_.error(here(start), "E-unit", "unknown unit '" + printableLine(suffix) + "' (known: m cm mm deg rad s ms N Nm)");
    q.plainZero = true;  // reported: not reported again as a unit mismatch
  }
  return Tok::QUANTITY;
}

int Lexer::next(SemValue& value, Loc& loc) {
  for (;;) {
    const char* start = cursor_;
    const char* YYMARKER = nullptr;
    /*!re2c
      re2c:api:style = free-form;
      re2c:define:YYCTYPE = "unsigned char";
      re2c:define:YYCURSOR = "cursor_";
      re2c:define:YYMARKER = "YYMARKER";
      re2c:yyfill:enable = 0;
      re2c:flags:utf-8 = 0;

      digits = [0-9]+;
      number = [-+]? (digits ("." [0-9]*)? | "." digits) ([eE] [-+]? digits)?;
      ident = [A-Za-z_][A-Za-z0-9_]*;

      "\x00" {
        if (start >= limit_) {
          cursor_ = limit_;
          loc = Loc{fileIndex_, line_, static_cast<uint32_t>(start - lineStart_ + 1), 0};
          // The last statement needs no final newline.
          if (!lastWasNewline_) { lastWasNewline_ = true; return Tok::NEWLINE; }
          return Tok::END_OF_FILE;
        }
        diags_.error(here(start), "E-char", "NUL byte in the script");
        continue;
      }
      [ \t\r\f\v]+ { continue; }
      "#" [^\n\x00]* { continue; }
      "\\" [ \t\r]* "\n" { ++line_; lineStart_ = cursor_; continue; }
      "\n" {
        loc = here(start);
        ++line_;
        lineStart_ = cursor_;
        nesting_ = 0;
        if (lastWasNewline_) continue;  // blank lines produce no tokens
        lastWasNewline_ = true;
        return Tok::NEWLINE;
      }
      "\"" ([^"\\\n\x00] | "\\" [^\n\x00])* "\"" {
        lastWasNewline_ = false;
        loc = here(start);
        std::string_view text(start + 1, static_cast<std::size_t>(cursor_ - start - 2));
        value.setText(text);
        if (printableLine(text) != text && text.find('\t') == std::string_view::npos)
          diags_.error(loc, "E-utf8", "string is not valid UTF-8 text");
        return Tok::STRING;
      }
      "\"" {
        lastWasNewline_ = false;
        while (cursor_ < limit_ && *cursor_ != '\n') ++cursor_;
        loc = here(start);
        diags_.error(loc, "E-string", "unterminated string: a string ends on its own line with \"");
        value.setText(std::string_view(start + 1, static_cast<std::size_t>(cursor_ - start - 1)));
        return Tok::STRING;
      }
      number [A-Za-z]* { lastWasNewline_ = false; loc = here(start); return number(start, value); }
      "attribute" { lastWasNewline_ = false; loc = here(start); return Tok::KW_ATTRIBUTE; }
      "in" { lastWasNewline_ = false; loc = here(start); return Tok::KW_IN; }
      "reasonability" { lastWasNewline_ = false; loc = here(start); return Tok::KW_REASONABILITY; }
      "color" { lastWasNewline_ = false; loc = here(start); return Tok::KW_COLOR; }
      "trsf" { lastWasNewline_ = false; loc = here(start); return Tok::KW_TRSF; }
      "device" { lastWasNewline_ = false; loc = here(start); return Tok::KW_DEVICE; }
      "function" { lastWasNewline_ = false; loc = here(start); return Tok::KW_FUNCTION; }
      "end" { lastWasNewline_ = false; loc = here(start); return Tok::KW_END; }
      "restrict" { lastWasNewline_ = false; loc = here(start); return Tok::KW_RESTRICT; }
      ident {
        lastWasNewline_ = false;
        loc = here(start);
        value.textStart = start;
        value.textLength = static_cast<uint32_t>(cursor_ - start);
        return Tok::NAME;
      }
      "{" { lastWasNewline_ = false; loc = here(start); return Tok::LBRACE; }
      "}" { lastWasNewline_ = false; loc = here(start); return Tok::RBRACE; }
      "(" { lastWasNewline_ = false; loc = here(start); return open(Tok::LPAREN, loc); }
      ")" { lastWasNewline_ = false; loc = here(start); return close(Tok::RPAREN); }
      "[" { lastWasNewline_ = false; loc = here(start); return open(Tok::LBRACKET, loc); }
      "]" { lastWasNewline_ = false; loc = here(start); return close(Tok::RBRACKET); }
      "," { lastWasNewline_ = false; loc = here(start); return Tok::COMMA; }
      "=" { lastWasNewline_ = false; loc = here(start); return Tok::EQUALS; }
      "*" { lastWasNewline_ = false; loc = here(start); return Tok::STAR; }
      "." { lastWasNewline_ = false; loc = here(start); return Tok::DOT; }
      ":" { lastWasNewline_ = false; loc = here(start); return Tok::COLON; }
      "<=" { lastWasNewline_ = false; loc = here(start); return Tok::LE; }
      ">=" { lastWasNewline_ = false; loc = here(start); return Tok::GE; }
      "<" { lastWasNewline_ = false; loc = here(start); return Tok::LT; }
      ">" { lastWasNewline_ = false; loc = here(start); return Tok::GT; }
      * {
        lastWasNewline_ = false;
        auto c = static_cast<unsigned char>(*start);
        std::string shown = c >= 0x20 && c < 0x7f ? std::string("'") + static_cast<char>(c) + "'" : printableLine(std::string_view(start, 1));
        diags_.error(here(start), c >= 0x80 ? "E-utf8" : "E-char",
                     c >= 0x80 ? "non-ASCII byte " + shown + " outside a string or comment" : "unexpected character " + shown);
        continue;  // reported; the rest of the line still gets checked
      }
    */
  }
}

}  // namespace labseq::lang
