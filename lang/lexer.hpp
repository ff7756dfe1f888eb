#pragma once
// The re2c lexer. It never fails: bad bytes become diagnostics and an INVALID token. It also
// closes a block left open: a declaration word at the start of a line (or the end of the file)
// inside a device or function block is reported and preceded by an UNCLOSED token, which the
// grammar takes for the block's `end`, so that the rest of the file parses as written.
// next() is the automaton of lexer.re, generated into lexer_next.hpp (included at the end) so
// that the parser inlines it; the rest is in lexer.cpp.
#include <cstdint>
#include <string>
#include <string_view>

#include "lang/ast_builder.hpp"
#include "lang/parser.hpp"

namespace labseq::lang {

class Diagnostics;

class Lexer {
 public:
  // Nesting of ( and [ beyond this is refused, which bounds the parser's stack on any input.
  static constexpr int kMaxNesting = 32;

  // `blocks` tells which block the parser is in; without it, no block is ever closed.
  Lexer(const SourceFile& file, uint32_t fileIndex, Diagnostics& diags, const AstBuilder* blocks = nullptr);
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
  std::string_view spacedUnit(const char* start, const char* word);
  std::string unknownUnit(std::string_view number, double value, std::string_view suffix);
  // attribute, color, trsf, device, function, restrict: only ever at the top level.
  int declarationWord(const char* start, Loc& loc, int kind) {
    bool lineStart = lastWasNewline_;
    lastWasNewline_ = false;
    loc = here(start);
    if (lineStart && blocks_ && blocks_->inBlock()) [[unlikely]] return unclosedBlock(start, loc);
    return kind;
  }
  // Reports the open block and returns UNCLOSED; the word at `resume` (null: the end of the
  // file) is read again after it, once the parser has closed the block.
  int unclosedBlock(const char* resume, Loc& loc);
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
  const AstBuilder* blocks_;
};

}  // namespace labseq::lang

#include "lang/lexer_next.hpp"  // generated from lang/lexer.re
