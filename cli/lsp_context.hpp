#pragma once
// What an LSP request sees: the database with the document's text, and where in a statement the
// cursor stands. Shared by completion, hover and navigation.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "lang/ast.hpp"
#include "runtime/database.hpp"
#include "runtime/vm/builtin.hpp"

namespace labseq::cli::lsp {

struct Context {
  const Database& db;
  const vm::BuiltinTable& builtins;
  std::string_view text;  // the document as the editor has it
  int file;               // its index in the database (Loc::file); -1 if it is none of its files
  std::function<std::string(uint32_t file)> uriOf;
};

enum class Block { Top, Function, Device };

// The statement under the cursor, as far as the cursor (continuation lines included).
struct Cursor {
  Block block = Block::Top;
  bool inComment = false;  // or in a string
  std::vector<std::string_view> words;  // the statement's complete words before the one being typed
  std::string_view typing;              // the word being typed: the non-blank characters before the cursor
  std::size_t typingColumn = 0;         // its byte column on the cursor's line (0-based)
  uint32_t line1 = 0;                   // the cursor's line, 1-based
};
Cursor cursorAt(std::string_view text, uint32_t line0, std::size_t byteCol);

// The name (letters, digits, _) under or just before the cursor, and its byte column; empty if none.
std::string_view nameAt(std::string_view line, std::size_t byteCol, std::size_t& start);

// The function of this document whose block contains the line (1-based), or null.
const lang::ast::FunctionDecl* functionAt(const Context& ctx, uint32_t line1);

// The language's own commands, which the compiler handles (the builtins have Signatures).
struct LanguageCommand {
  std::string_view name, syntax, summary;
};
const std::vector<LanguageCommand>& languageCommands();

// "move <target>", "selectslot <device> FREE|FULL <displacement>", "fmove [force control] ...".
std::string signatureLine(const vm::Signature& s);

}  // namespace labseq::cli::lsp
