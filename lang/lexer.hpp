#pragma once
// The re2c lexer (lexer.re). It never fails: bad bytes become diagnostics and an INVALID token.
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
  Loc here(const char* tokenStart) const;
  int number(const char* start, SemValue& value);
  int open(int kind, const Loc& loc);
  int close(int kind);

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
