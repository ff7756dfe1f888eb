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
  Parser::symbol_type next();
  // True once after the lexer returned INVALID (already reported): the parser's own syntax error
  // for it would only repeat the same problem.
  bool takeInvalid() {
    bool was = invalidPending_;
    invalidPending_ = false;
    return was;
  }

 private:
  Loc here(const char* tokenStart) const;
  Parser::symbol_type number(const char* start, Loc loc);
  Parser::symbol_type open(Parser::symbol_type tok);
  Parser::symbol_type close(Parser::symbol_type tok);

  const char* cursor_;
  const char* limit_;
  const char* lineStart_;
  uint32_t line_ = 1;
  uint32_t fileIndex_;
  int nesting_ = 0;
  bool lastWasNewline_ = true;
  bool invalidPending_ = false;
  Diagnostics& diags_;
};

}  // namespace labseq::lang
