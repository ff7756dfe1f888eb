#include "lang/parse.hpp"

#include "lang/lexer.hpp"

namespace labseq::lang {

ast::File parseFile(const SourceFile& file, uint32_t fileIndex, Diagnostics& diags) {
  ast::File out;
  Lexer lexer(file, fileIndex, diags);
  Parser parser(lexer, out, diags);
  parser.parse();
  return out;
}

}  // namespace labseq::lang
