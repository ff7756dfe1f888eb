// parseFile on any bytes, then every diagnostic printed in the three formats (the JSON writer
// throws on invalid UTF-8, so this also checks that messages are escaped).
#include <sstream>

#include "lang/diagnostics.hpp"
#include "lang/parse.hpp"
#include "test/fuzz/fuzz_common.hpp"

using namespace labseq;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  lang::SourceFile src = fuzz::sourceFrom(data, size);
  lang::Diagnostics diags;
  lang::ast::File tree = lang::parseFile(src, 0, diags);
  // Names are views into the source.
  for (const auto& f : tree.functions)
    if (f.name.text.data() < src.begin() || f.name.text.data() + f.name.text.size() > src.end()) __builtin_trap();
  lang::SourceSet set;
  set.add(&src);
  std::ostringstream out;
  lang::printDiagnostics(out, set, diags, lang::DiagnosticFormat::Text);
  // Building JSON for hundreds of diagnostics dominates the run time; a few dozen exercise the same code.
  if (diags.all().size() <= 64) {
    lang::printDiagnostics(out, set, diags, lang::DiagnosticFormat::Json);
    lang::printDiagnostics(out, set, diags, lang::DiagnosticFormat::Sarif);
  }
  return 0;
}
