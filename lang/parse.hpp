#pragma once
#include "lang/ast.hpp"
#include "lang/diagnostics.hpp"

namespace labseq::lang {

// Parses one file. Never throws on bad input: every problem becomes a diagnostic and the tree holds
// whatever declarations parsed cleanly.
ast::File parseFile(const SourceFile& file, uint32_t fileIndex, Diagnostics& diags);

}  // namespace labseq::lang
