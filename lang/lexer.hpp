#pragma once
// The re2c lexer. It never fails: bad bytes become diagnostics and an INVALID token.
// next() is the automaton of lexer.re, generated into lexer_next.hpp (included at the end) so
// that the parser inlines it; the rest is in lexer.cpp.
#include <cstdint>

#include "lang/parser.hpp"

namespace labseq::lang {

class Diagnostics;

class Lexer {
 public:
  // Nesting of ( and [ beyond this is refused, which bounds the parser's stack on any input.
  static constexpr int kMaxNesting = 32;

  Lexer(const SourceFile& file, uint32_t fileIndex, Diagnostics& diags);
  // The next token's kind; fills its value and location.
  int next(SemValue& value, Loc& loc);
  // True once after the lexer returned INVALID (already reported): the parser's own syntax error
  // for it would only repeat the same problem.
  bool takeInvalid() {
    bool was = invalidPending_;
    invalidPending_ = false;
    return was;
  }

 private:
  using Tok = Parser::token;
  Loc here(const char* tokenStart) const {
    return Loc{fileIndex_, line_, static_cast<uint32_t>(tokenStart - lineStart_ + 1), static_cast<uint32_t>(cursor_ - tokenStart)};
  }
  int number(const char* start, SemValue& value);
  int open(int kind, const Loc& loc) { return ++nesting_ > kMaxNesting ? tooDeep(loc) : kind; }
  int close(int kind) {
    if (nesting_ > 0) --nesting_;
    return kind;
  }
  // Cold paths, out of line: each reports a diagnostic.
  int tooDeep(const Loc& loc);
  void reportNul(const char* at);
  void checkString(const Loc& loc, std::string_view text);
  void reportUnterminated(const Loc& loc);
  void reportUnexpected(const char* at);

  const char* cursor_;
  const char* limit_;
  const char* lineStart_;
  uint32_t line_ = 1;
  uint32_t fileIndex_;
  int nesting_ = 0;
  bool lastWasNewline_ = true;
  bool invalidPending_ = false;
  uint32_t nestingReportedLine_ = 0;
  Diagnostics& diags_;
};

}  // namespace labseq::lang

#include "lang/lexer_next.hpp"  // generated from lang/lexer.re
