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

Parser::symbol_type Lexer::open(Parser::symbol_type tok) {
  if (++nesting_ > kMaxNesting) {
    diags_.error(tok.location, "E-nesting", "nesting deeper than " + std::to_string(kMaxNesting) + " levels");
    invalidPending_ = true;
    return Parser::make_INVALID(tok.location);
  }
  return tok;
}

Parser::symbol_type Lexer::close(Parser::symbol_type tok) {
  if (nesting_ > 0) --nesting_;
  return tok;
}

Parser::symbol_type Lexer::number(const char* start, Loc loc) {
  const char* unitStart = start;
  while (unitStart < cursor_ && !((*unitStart >= 'A' && *unitStart <= 'Z') || (*unitStart >= 'a' && *unitStart <= 'z'))) ++unitStart;
  // An exponent's 'e' belongs to the number, not to the unit.
  if (unitStart < cursor_ && (*unitStart == 'e' || *unitStart == 'E') && unitStart + 1 < cursor_ &&
      (unitStart[1] == '-' || unitStart[1] == '+' || (unitStart[1] >= '0' && unitStart[1] <= '9'))) {
    unitStart += 2;
    while (unitStart < cursor_ && *unitStart >= '0' && *unitStart <= '9') ++unitStart;
  }
  const char* numStart = (*start == '+') ? start + 1 : start;
  double value = 0;
  auto [end, ec] = std::from_chars(numStart, unitStart, value);
  ast::Quantity q;
  q.loc = loc;
  if (ec != std::errc() || end != unitStart || !std::isfinite(value)) {
    diags_.error(loc, "E-number", "'" + printableLine(std::string_view(start, static_cast<std::size_t>(cursor_ - start))) + "' is not a valid number");
    return Parser::make_QUANTITY(q, loc);
  }
  std::string_view suffix(unitStart, static_cast<std::size_t>(cursor_ - unitStart));
  if (suffix.empty()) {
    q.value = value;
    q.plainZero = value == 0.0;
  } else if (auto unit = unitFromSuffix(suffix)) {
    q.value = value * unit->toSI;
    q.dim = unit->dim;
  } else {
    diags_.error(loc, "E-unit", "unknown unit '" + printableLine(suffix) + "' (known: m cm mm deg rad s ms N Nm)");
  }
  return Parser::make_QUANTITY(q, loc);
}

Parser::symbol_type Lexer::next() {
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
          Loc loc{fileIndex_, line_, static_cast<uint32_t>(start - lineStart_ + 1), 0};
          // The last statement needs no final newline.
          if (!lastWasNewline_) { lastWasNewline_ = true; return Parser::make_NEWLINE(loc); }
          return Parser::make_END_OF_FILE(loc);
        }
        diags_.error(here(start), "E-char", "NUL byte in the script");
        continue;
      }
      [ \t\r\f\v]+ { continue; }
      "#" [^\n\x00]* { continue; }
      "\\" [ \t\r]* "\n" { ++line_; lineStart_ = cursor_; continue; }
      "\n" {
        Loc loc = here(start);
        ++line_;
        lineStart_ = cursor_;
        nesting_ = 0;
        if (lastWasNewline_) continue;  // blank lines produce no tokens
        lastWasNewline_ = true;
        return Parser::make_NEWLINE(loc);
      }
      "\"" ([^"\\\n\x00] | "\\" [^\n\x00])* "\"" {
        lastWasNewline_ = false;
        Loc loc = here(start);
        std::string_view body(start + 1, static_cast<std::size_t>(cursor_ - start - 2));
        if (printableLine(body) != body && body.find('\t') == std::string_view::npos)
          diags_.error(loc, "E-utf8", "string is not valid UTF-8 text");
        return Parser::make_STRING(body, loc);
      }
      "\"" {
        lastWasNewline_ = false;
        while (cursor_ < limit_ && *cursor_ != '\n') ++cursor_;
        diags_.error(here(start), "E-string", "unterminated string: a string ends on its own line with \"");
        return Parser::make_STRING(std::string_view(start + 1, static_cast<std::size_t>(cursor_ - start - 1)), here(start));
      }
      number [A-Za-z]* { lastWasNewline_ = false; return number(start, here(start)); }
      "attribute" { lastWasNewline_ = false; return Parser::make_KW_ATTRIBUTE(here(start)); }
      "in" { lastWasNewline_ = false; return Parser::make_KW_IN(here(start)); }
      "reasonability" { lastWasNewline_ = false; return Parser::make_KW_REASONABILITY(here(start)); }
      "color" { lastWasNewline_ = false; return Parser::make_KW_COLOR(here(start)); }
      "trsf" { lastWasNewline_ = false; return Parser::make_KW_TRSF(here(start)); }
      "device" { lastWasNewline_ = false; return Parser::make_KW_DEVICE(here(start)); }
      "function" { lastWasNewline_ = false; return Parser::make_KW_FUNCTION(here(start)); }
      "end" { lastWasNewline_ = false; return Parser::make_KW_END(here(start)); }
      "restrict" { lastWasNewline_ = false; return Parser::make_KW_RESTRICT(here(start)); }
      ident {
        lastWasNewline_ = false;
        return Parser::make_NAME(std::string_view(start, static_cast<std::size_t>(cursor_ - start)), here(start));
      }
      "{" { lastWasNewline_ = false; return Parser::make_LBRACE(here(start)); }
      "}" { lastWasNewline_ = false; return Parser::make_RBRACE(here(start)); }
      "(" { lastWasNewline_ = false; return open(Parser::make_LPAREN(here(start))); }
      ")" { lastWasNewline_ = false; return close(Parser::make_RPAREN(here(start))); }
      "[" { lastWasNewline_ = false; return open(Parser::make_LBRACKET(here(start))); }
      "]" { lastWasNewline_ = false; return close(Parser::make_RBRACKET(here(start))); }
      "," { lastWasNewline_ = false; return Parser::make_COMMA(here(start)); }
      "=" { lastWasNewline_ = false; return Parser::make_EQUALS(here(start)); }
      "*" { lastWasNewline_ = false; return Parser::make_STAR(here(start)); }
      "." { lastWasNewline_ = false; return Parser::make_DOT(here(start)); }
      ":" { lastWasNewline_ = false; return Parser::make_COLON(here(start)); }
      "<=" { lastWasNewline_ = false; return Parser::make_LE(here(start)); }
      ">=" { lastWasNewline_ = false; return Parser::make_GE(here(start)); }
      "<" { lastWasNewline_ = false; return Parser::make_LT(here(start)); }
      ">" { lastWasNewline_ = false; return Parser::make_GT(here(start)); }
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
