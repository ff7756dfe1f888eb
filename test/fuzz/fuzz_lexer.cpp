// Tokens until end of file: the lexer must terminate (at most one token per byte, plus the final
// end of line) and never read outside the buffer.
#include "lang/diagnostics.hpp"
#include "lang/lexer.hpp"
#include "test/fuzz/fuzz_common.hpp"
#include "test/fuzz/lexer_compat.hpp"

using namespace labseq;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  lang::SourceFile src = fuzz::sourceFrom(data, size);
  lang::Diagnostics diags;
  lang::Lexer lexer(src, 0, diags);
  lang::Loc loc;
  for (std::size_t n = 0; fuzz::nextToken(lexer, loc); ++n) {
    if (n > size + 1) __builtin_trap();  // no progress: the lexer loops
    if (loc.line == 0 || loc.col == 0) __builtin_trap();
  }
  // Every diagnostic points into the file.
  for (const auto& d : diags.all())
    if (d.loc.line == 0 || d.loc.line > size + 1) __builtin_trap();
  return 0;
}
