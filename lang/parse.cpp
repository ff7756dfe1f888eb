#include "lang/parse.hpp"

#include "lang/ast_builder.hpp"
#include "lang/lexer.hpp"

namespace labseq::lang {

ast::File parseFile(const SourceFile& file, uint32_t fileIndex, Diagnostics& diags) {
  ast::File out;
  // Reserved above a typical density (a line of ~35 bytes has a few arguments), so that they
  // rarely regrow; pages reserved but never written cost nothing.
  out.args.reserve(file.size() / 8);
  out.factors.reserve(file.size() / 12);
  out.statements.reserve(file.size() / 16);
  out.assigns.reserve(file.size() / 64);
  AstBuilder builder(out);
  Lexer lexer(file, fileIndex, diags, &builder);
  Parser parser(lexer, builder, diags);
  parser.parse();
  builder.finish();
  return out;
}

}  // namespace labseq::lang
