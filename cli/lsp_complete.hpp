#pragma once
// textDocument/completion: what may stand at the cursor, from the statement's words so far and
// the database's names.
#include <nlohmann/json.hpp>

#include "cli/lsp_context.hpp"

namespace labseq::cli::lsp {

// A CompletionList for the position (0-based line, UTF-16 character).
nlohmann::json complete(const Context& ctx, uint32_t line0, uint32_t character);

}  // namespace labseq::cli::lsp
