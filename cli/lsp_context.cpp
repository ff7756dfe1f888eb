#include "cli/lsp_context.hpp"

#include "cli/lsp_text.hpp"

namespace labseq::cli::lsp {

namespace {

std::string_view firstWord(std::string_view line) {
  std::size_t b = line.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  std::size_t e = b;
  while (e < line.size() && isNameChar(line[e])) ++e;
  return line.substr(b, e - b);
}

bool continues(std::string_view line) {
  std::size_t e = line.find_last_not_of(" \t");
  return e != std::string_view::npos && line[e] == '\\';
}

// Blanks out a comment (and notes whether `stop` lies in a comment or a string).
std::string_view code(std::string_view line, std::size_t stop, bool& inComment) {
  bool inString = false;
  for (std::size_t i = 0; i < line.size() && i < stop; ++i) {
    if (line[i] == '"' && (i == 0 || line[i - 1] != '\\')) inString = !inString;
    else if (line[i] == '#' && !inString) {
      inComment = true;
      return line.substr(0, i);
    }
  }
  inComment = inComment || inString;
  return line.substr(0, std::min(stop, line.size()));
}

void splitWords(std::string_view s, std::vector<std::string_view>& out) {
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\\')) ++i;
    std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
}

}  // namespace

Cursor cursorAt(std::string_view text, uint32_t line0, std::size_t byteCol) {
  Cursor c;
  c.line1 = line0 + 1;
  std::string_view line = lineAt(text, line0);
  byteCol = std::min(byteCol, line.size());
  // The block: the nearest `function` or `device` line above without an `end` in between.
  for (uint32_t l = line0; l-- > 0;) {
    std::string_view w = firstWord(lineAt(text, l));
    if (w == "end") break;
    if (w == "function") c.block = Block::Function;
    if (w == "device") c.block = Block::Device;
    if (c.block != Block::Top) break;
  }
  if (firstWord(line) == "end" || firstWord(line) == "function" || firstWord(line) == "device") c.block = Block::Top;
  // The statement's earlier lines, when they end in a continuation.
  uint32_t first = line0;
  while (first > 0 && continues(lineAt(text, first - 1))) --first;
  std::vector<std::string_view> words;
  for (uint32_t l = first; l < line0; ++l) {
    bool comment = false;
    splitWords(code(lineAt(text, l), std::string_view::npos, comment), words);
  }
  std::string_view here = code(line, byteCol, c.inComment);
  if (c.inComment) return c;
  std::size_t b = here.size();
  while (b > 0 && here[b - 1] != ' ' && here[b - 1] != '\t') --b;
  c.typing = here.substr(b);
  c.typingColumn = b;
  splitWords(here.substr(0, b), words);
  c.words = std::move(words);
  return c;
}

std::string_view nameAt(std::string_view line, std::size_t byteCol, std::size_t& start) {
  byteCol = std::min(byteCol, line.size());
  std::size_t b = byteCol, e = byteCol;
  while (b > 0 && isNameChar(line[b - 1])) --b;
  while (e < line.size() && isNameChar(line[e])) ++e;
  start = b;
  if (b == e || (line[b] >= '0' && line[b] <= '9')) return {};
  return line.substr(b, e - b);
}

const lang::ast::FunctionDecl* functionAt(const Context& ctx, uint32_t line1) {
  if (ctx.file < 0) return nullptr;
  for (const auto& sig : ctx.db.declarations().functions())
    if (static_cast<int>(sig.fileIndex) == ctx.file && sig.decl && sig.decl->name.loc.line <= line1 && line1 <= sig.decl->endLoc.line)
      return sig.decl;
  return nullptr;
}

const std::vector<LanguageCommand>& languageCommands() {
  static const std::vector<LanguageCommand> kCommands = {
      {"checkstate", "checkstate [REQUIRES attribute=value ...] [CHANGES attribute=value ...]",
       "the function's rule: what must hold before it runs, and what it changes when it completes"},
      {"call", "call <function> [arguments]", "run a function (a sub-script or a high-level function)"},
      {"callif", "callif TRANS|ROT <trsf> <|<=|>|>= <limit> <function> [arguments]",
       "call the function if the norm of the transform's translation (TRANS) or its rotation angle (ROT) compares true with the limit"},
      {"settrsf", "settrsf <trsf> (<x y z rx ry rz> | <trsf2>)", "set a transform to a coordspec or to another transform"},
      {"newtrsf", "newtrsf <trsf> <x y z rx ry rz>", "a transform visible until the script is left"},
      {"multtrsf", "multtrsf <trsf> <trsf2>", "trsf = trsf * trsf2"},
  };
  return kCommands;
}

std::string signatureLine(const vm::Signature& s) {
  std::string out = s.name;
  for (const auto& p : s.params) {
    std::string label;
    if (p.kind == vm::ArgKind::Keyword) {
      for (const auto& k : p.keywords) label += (label.empty() ? "" : "|") + k;
    } else {
      label = p.label;
    }
    out += p.optional ? " [" + label + "]" : p.kind == vm::ArgKind::Keyword ? " " + label : " <" + label + ">";
  }
  return out;
}

}  // namespace labseq::cli::lsp
