// re2c lexer for .seq files: the automaton of Lexer::next, generated into a header that
// lexer.hpp includes, so that the parser's loop inlines it (one call a token saved). Its cold
// paths, numbers and diagnostics, are out of line in lexer.cpp.
// The buffer ends with a NUL sentinel (SourceFile guarantees it); a NUL before the end is an
// error, not the end of input.
#pragma once

namespace labseq::lang {

// Always inlined: the parser calls it once a token, from one place.
[[gnu::always_inline]] inline int Lexer::next(SemValue& value, Loc& loc) {
  for (;;) {
    while (*cursor_ == ' ' || *cursor_ == '\t') ++cursor_;  // the usual separators, without restarting the automaton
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
          if (blocks_ && blocks_->inBlock()) return unclosedBlock(nullptr, loc);
          return Tok::END_OF_FILE;
        }
        reportNul(start);
        continue;
      }
      [ \t\r\f\v]+ { continue; }
      "#" [^\n\x00]* { continue; }
      "\\" [ \t\r]* ("#" [^\n\x00]*)? "\n" { ++line_; lineStart_ = cursor_; continue; }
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
        for (char c : text)
          if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) {
            checkString(loc, text);  // control or non-ASCII bytes: is it valid UTF-8?
            break;
          }
        return Tok::STRING;
      }
      "\"" {
        lastWasNewline_ = false;
        while (cursor_ < limit_ && *cursor_ != '\n') ++cursor_;
        loc = here(start);
        reportUnterminated(loc);
        value.setText(std::string_view(start + 1, static_cast<std::size_t>(cursor_ - start - 1)));
        return Tok::STRING;
      }
      // A unit is letters; other bytes after a number (90°, 5µm) are a mistaken unit, reported as one.
      number ([A-Za-z] | [\x80-\xff])* { lastWasNewline_ = false; loc = here(start); return number(start, value); }
      "attribute" { return declarationWord(start, loc, Tok::KW_ATTRIBUTE); }
      "in" { lastWasNewline_ = false; loc = here(start); return Tok::KW_IN; }
      "reasonability" { lastWasNewline_ = false; loc = here(start); return Tok::KW_REASONABILITY; }
      "color" { return declarationWord(start, loc, Tok::KW_COLOR); }
      "trsf" { return declarationWord(start, loc, Tok::KW_TRSF); }
      "device" { return declarationWord(start, loc, Tok::KW_DEVICE); }
      "function" { return declarationWord(start, loc, Tok::KW_FUNCTION); }
      "end" { lastWasNewline_ = false; loc = here(start); return Tok::KW_END; }
      "restrict" { return declarationWord(start, loc, Tok::KW_RESTRICT); }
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
        reportUnexpected(start);
        continue;  // reported; the rest of the line still gets checked
      }
    */
  }
}

}  // namespace labseq::lang
