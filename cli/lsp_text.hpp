#pragma once
// Text positions as the LSP counts them and as the front end does: LSP lines and characters are
// 0-based and count UTF-16 code units; a lang::Loc is 1-based and counts bytes. Also file URIs.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "lang/source.hpp"

namespace labseq::cli::lsp {

// file:///a%20b/c.seq <-> /a b/c.seq; empty for a URI of another scheme.
std::string uriToPath(std::string_view uri);
std::string pathToUri(std::string_view path);

// Line `line0` (0-based) of text, without its line ending; empty past the end.
std::string_view lineAt(std::string_view text, uint32_t line0);
// The byte offset into `line` of UTF-16 position `character` (clamped to the line).
std::size_t byteColumn(std::string_view line, uint32_t character);
// The UTF-16 position of byte offset `bytes` into `line` (its end for an offset past it).
uint32_t utf16Column(std::string_view line, std::size_t bytes);
// The byte offset into text of an LSP position (clamped to the text).
std::size_t byteOffset(std::string_view text, uint32_t line0, uint32_t character);

nlohmann::json position(uint32_t line0, uint32_t character);
// The LSP range of a Loc's span, in the file's text.
nlohmann::json rangeOf(std::string_view text, const lang::Loc& loc);

// Applies one contentChanges entry of didChange: a range replaced, or (no range) the whole text.
void applyChange(std::string& text, const nlohmann::json& change);

inline bool isNameChar(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'; }

}  // namespace labseq::cli::lsp
