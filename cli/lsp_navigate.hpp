#pragma once
// textDocument/hover, definition, references and documentSymbol over the database's declarations
// and the functions' bodies.
#include <nlohmann/json.hpp>

#include "cli/lsp_context.hpp"

namespace labseq::cli::lsp {

// A Hover (markdown), or null where there is nothing to say.
nlohmann::json hover(const Context& ctx, uint32_t line0, uint32_t character);
// The Location where the name under the cursor is declared, or null.
nlohmann::json definition(const Context& ctx, uint32_t line0, uint32_t character);
// Every Location that names the same declaration (functions, transforms, devices, colors,
// attributes), over the whole database.
nlohmann::json references(const Context& ctx, uint32_t line0, uint32_t character, bool includeDeclaration);
// The document's declarations as DocumentSymbols, in file order.
nlohmann::json documentSymbols(const Context& ctx);

}  // namespace labseq::cli::lsp
