#include "lang/parse.hpp"

#include "lang/ast_builder.hpp"
#include "lang/lexer.hpp"

namespace labseq::lang {

ast::File parseFile(const SourceFile& file, uint32_t fileIndex, Diagnostics& diags) {
  ast::File out;
  // Reserving for a typical density (a few arguments a line) avoids most regrowth.
  out.args.reserve(file.size() / 12);
  out.factors.reserve(file.size() / 24);
  AstBuilder builder(out);
  Lexer lexer(file, fileIndex, diags);
  Parser parser(lexer, builder, diags);
  parser.parse();
  builder.finish();
  return out;
}

}  // namespace labseq::lang
