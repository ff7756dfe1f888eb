#pragma once
// The source as physical lines of tokens, comments and continuations: what the parser's lexer
// drops (comments, line continuations, spacing) and a tool that rewrites the text must keep.
// A scan of its own beside lexer.re, so the parser's automaton stays as fast as it is; it splits
// tokens exactly as lexer.re does for text that lexes without errors (formatSource checks its
// output against the real lexer, so a disagreement can never change a script).
#include <cstdint>
#include <string_view>
#include <vector>

namespace labseq::lang {

struct LayoutToken {
  enum class Kind : uint8_t { Word, Number, String, Punct };
  Kind kind;
  std::string_view text;  // a view into the scanned text, exactly as written
};

struct LayoutLine {
  uint32_t firstToken = 0;   // this line's tokens: LayoutText::tokens[firstToken, firstToken + tokenCount)
  uint32_t tokenCount = 0;
  std::string_view comment;  // "#..." without trailing whitespace (CR included); empty if none
  bool continued = false;    // ends with a `\` continuation
};

struct LayoutText {
  std::vector<LayoutToken> tokens;
  std::vector<LayoutLine> lines;  // one per physical line, in order; line i is source line i + 1
};

// Splits `text` into lines. Bytes that the lexer would refuse become one-byte Punct tokens.
void scanLayout(std::string_view text, LayoutText& out);

}  // namespace labseq::lang
