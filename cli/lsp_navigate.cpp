#include "cli/lsp_navigate.hpp"

#include <algorithm>
#include <cstdio>

#include "cli/lsp_text.hpp"
#include "lang/statecheck.hpp"

namespace labseq::cli::lsp {

namespace {

using json = nlohmann::json;
namespace ast = lang::ast;

// LSP SymbolKind values.
enum SymbolKindValue { kModule = 2, kProperty = 7, kEnum = 10, kFunction = 12, kVariable = 13, kConstant = 14 };

json location(const Context& ctx, const lang::Loc& loc) {
  const lang::SourceFile* src = ctx.db.sources().file(loc.file);
  std::string_view text = static_cast<int>(loc.file) == ctx.file ? ctx.text : src ? src->text() : std::string_view();
  return {{"uri", ctx.uriOf(loc.file)}, {"range", rangeOf(text, loc)}};
}

json markdown(std::string value) { return {{"contents", {{"kind", "markdown"}, {"value", std::move(value)}}}}; }

std::string code(std::string_view line) { return "```seq\n" + std::string(line) + "\n```"; }

const ast::Param* paramNamed(const ast::FunctionDecl* fn, std::string_view name) {
  if (!fn) return nullptr;
  for (const auto& p : fn->params)
    if (p.name.text == name) return &p;
  return nullptr;
}

// The name under the cursor, with the statement's first word (the command) and the name's place in it.
struct Word {
  std::string_view name;
  std::size_t start = 0;
  std::string_view command;     // the line's first word
  std::string_view secondWord;  // after it, for sub-commands
  bool isCommand = false;       // the name is the first word
  bool isSubcommand = false;    // the name is the second word after a command with sub-commands
  bool isMember = false;        // after a `.`: a device's frame, not a declaration
  bool inComment = false;
};

Word wordAt(const Context& ctx, uint32_t line0, uint32_t character) {
  std::string_view line = lineAt(ctx.text, line0);
  std::size_t col = byteColumn(line, character);
  Word w;
  w.name = nameAt(line, col, w.start);
  Cursor c = cursorAt(ctx.text, line0, w.start);
  w.inComment = c.inComment;
  if (w.name.empty() || w.inComment) return w;
  w.isMember = w.start > 0 && line[w.start - 1] == '.';
  std::size_t b = line.find_first_not_of(" \t");
  w.isCommand = b == w.start && c.block == Block::Function;
  std::size_t cmdEnd = b;
  while (cmdEnd < line.size() && isNameChar(line[cmdEnd])) ++cmdEnd;
  if (b != std::string_view::npos) {
    w.command = line.substr(b, cmdEnd - b);
    std::size_t s = line.find_first_not_of(" \t", cmdEnd);
    w.isSubcommand = c.block == Block::Function && s == w.start && ctx.builtins.hasSubcommands(w.command);
  }
  return w;
}

std::string functionHeader(const lang::FunctionSignature& sig) {
  std::string out = "function " + std::string(sig.decl->name.text);
  if (!sig.decl->params.empty()) {
    out += "(";
    for (std::size_t i = 0; i < sig.decl->params.size(); ++i)
      out += (i ? ", " : "") + std::string(sig.decl->params[i].name.text) + ": " + std::string(sig.decl->params[i].kind.text);
    out += ")";
  }
  return out;
}

std::string functionHover(const Context& ctx, const lang::FunctionSignature& sig) {
  std::string out = code(functionHeader(sig));
  if (!sig.decl->params.empty()) {
    out += "\n\nParameters:";
    for (const auto& p : sig.decl->params) out += "\n- `" + std::string(p.name.text) + "`: " + std::string(p.kind.text);
  }
  // The summary needs every function compiled: the current program, else the last clean one.
  auto program = ctx.db.program();
  bool stale = !program;
  if (!program) program = ctx.db.lastGood();
  int index = program ? program->findFunction(sig.decl->name.text) : -1;
  if (index >= 0) out += "\n\n`" + lang::formatSummary(*program, lang::summarize(*program, static_cast<uint32_t>(index))) + "`" + (stale ? " (from the last clean check)" : "");
  out += "\n\n" + sig.file + ":" + std::to_string(sig.decl->name.loc.line);
  return out;
}

std::string deviceHover(const vm::Device& d) {
  std::string out = code("device " + d.name);
  char buf[128];
  if (d.hasStation) {
    std::snprintf(buf, sizeof buf, "%.3g m %.3g m %.4g deg", d.station[0], d.station[1], d.station[2] * 180.0 / 3.14159265358979323846);
    out += "\n\nstation " + std::string(buf);
  } else {
    out += "\n\nno station";
  }
  for (const auto& [key, value] : d.properties) out += "\n\n" + key + " " + value;
  if (!d.frames.empty()) {
    out += "\n\nframes:";
    for (const auto& f : d.frames) out += " " + f.name;
  }
  return out;
}

std::string_view declaringLine(const Context& ctx, const lang::Loc& loc) {
  const lang::SourceFile* src = ctx.db.sources().file(loc.file);
  std::string_view text = static_cast<int>(loc.file) == ctx.file ? ctx.text : src ? src->text() : std::string_view();
  std::string_view line = lineAt(text, loc.line - 1);
  std::size_t hash = line.find('#');
  line = line.substr(0, hash);
  while (!line.empty() && (line.back() == ' ' || line.back() == '\t')) line.remove_suffix(1);
  while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
  return line;
}

// Every use of `name` in the function bodies and restrictions; `kind` tells an attribute (named
// as a checkstate key) from the rest (names and position-equation terms).
void collectUses(const Context& ctx, std::string_view name, lang::SymbolKind kind, std::vector<lang::Loc>& out) {
  const auto& decls = ctx.db.declarations();
  auto statement = [&](const ast::Statement& st) {
    for (const auto& a : st.args) {
      if (kind == lang::SymbolKind::Attribute) {
        if (a.type == ast::ArgType::Assign && a.assign().key.text == name) out.push_back(a.assign().key.loc);
        continue;
      }
      if (a.type == ast::ArgType::Name && a.text == name) out.push_back(a.loc);
      for (const auto& f : a.factors())
        if (f.name.text == name) out.push_back(f.name.loc);
    }
  };
  for (uint32_t i = 0; i < decls.functions().size(); ++i) {
    const auto& sig = decls.functions()[i];
    if (!sig.decl || paramNamed(sig.decl, name)) continue;  // there the name is the parameter
    for (const auto& st : sig.decl->body) statement(st);
    for (const ast::Statement* st : decls.restrictionsOf(i)) {
      if (kind == lang::SymbolKind::Function && st->command.text == name) out.push_back(st->command.loc);
      statement(*st);
    }
  }
}

}  // namespace

json hover(const Context& ctx, uint32_t line0, uint32_t character) {
  Word w = wordAt(ctx, line0, character);
  if (w.name.empty() || w.inComment || w.isMember) return nullptr;
  if (w.isCommand) {
    for (const auto& lc : languageCommands())
      if (lc.name == w.name) return markdown(code(lc.syntax) + "\n\n" + std::string(lc.summary));
    if (const auto* b = ctx.builtins.find(w.name)) return markdown(code(signatureLine(b->signature)) + "\n\n" + b->signature.summary);
    if (ctx.builtins.hasSubcommands(w.name)) {
      std::string out = "sub-commands:";
      for (const auto& b : ctx.builtins.all())
        if (b.signature.name.rfind(std::string(w.name) + " ", 0) == 0) out += "\n\n" + code(signatureLine(b.signature)) + "\n" + b.signature.summary;
      return markdown(out);
    }
    return nullptr;
  }
  if (w.isSubcommand) {
    if (const auto* b = ctx.builtins.find(std::string(w.command) + " " + std::string(w.name)))
      return markdown(code(signatureLine(b->signature)) + "\n\n" + b->signature.summary);
  }
  uint32_t line1 = line0 + 1;
  if (const ast::Param* p = paramNamed(functionAt(ctx, line1), w.name))
    return markdown(code(std::string(p->name.text) + ": " + std::string(p->kind.text)) + "\n\nparameter");
  const auto& decls = ctx.db.declarations();
  const lang::Symbol* sym = decls.find(w.name);
  if (!sym) return nullptr;
  const vm::Program& prog = decls.program();
  switch (sym->kind) {
    case lang::SymbolKind::Function: return markdown(functionHover(ctx, decls.functions()[sym->index]));
    case lang::SymbolKind::Device: return markdown(deviceHover(prog.devices[sym->index]));
    case lang::SymbolKind::Attribute: {
      const auto& a = prog.attributes[sym->index];
      std::string out = "attribute " + a.name + " in {";
      for (std::size_t i = 0; i < a.values.size(); ++i) out += (i ? ", " : "") + a.values[i];
      out += "} = " + a.values[a.initial] + (a.reasonability ? "  reasonability" : "");
      return markdown(code(out));
    }
    case lang::SymbolKind::Color:
    case lang::SymbolKind::Trsf: return markdown(code(declaringLine(ctx, sym->loc)));
  }
  return nullptr;
}

json definition(const Context& ctx, uint32_t line0, uint32_t character) {
  Word w = wordAt(ctx, line0, character);
  if (w.name.empty() || w.inComment || w.isMember || w.isCommand || w.isSubcommand) return nullptr;
  if (const ast::Param* p = paramNamed(functionAt(ctx, line0 + 1), w.name)) return location(ctx, p->name.loc);
  const lang::Symbol* sym = ctx.db.declarations().find(w.name);
  return sym ? location(ctx, sym->loc) : json(nullptr);
}

json references(const Context& ctx, uint32_t line0, uint32_t character, bool includeDeclaration) {
  json out = json::array();
  Word w = wordAt(ctx, line0, character);
  if (w.name.empty() || w.inComment || w.isMember || w.isCommand || w.isSubcommand || paramNamed(functionAt(ctx, line0 + 1), w.name)) return out;
  const lang::Symbol* sym = ctx.db.declarations().find(w.name);
  if (!sym) return out;
  std::vector<lang::Loc> locs;
  if (includeDeclaration) locs.push_back(sym->loc);
  collectUses(ctx, w.name, sym->kind, locs);
  std::sort(locs.begin(), locs.end(), [](const lang::Loc& a, const lang::Loc& b) { return std::tie(a.file, a.line, a.col) < std::tie(b.file, b.line, b.col); });
  for (const auto& loc : locs) out.push_back(location(ctx, loc));
  return out;
}

json documentSymbols(const Context& ctx) {
  struct Entry {
    lang::Loc loc;
    uint32_t endLine;
    json symbol;
  };
  std::vector<Entry> entries;
  if (ctx.file < 0) return json::array();
  const auto& decls = ctx.db.declarations();
  auto add = [&](std::string_view name, int kind, std::string detail, const lang::Loc& loc, uint32_t endLine) {
    json sel = rangeOf(ctx.text, loc);
    json range = {{"start", position(loc.line - 1, 0)}, {"end", position(endLine - 1, utf16Column(lineAt(ctx.text, endLine - 1), std::string_view::npos))}};
    entries.push_back({loc, endLine, {{"name", name}, {"kind", kind}, {"detail", detail}, {"range", range}, {"selectionRange", sel}}});
  };
  for (const auto& sig : decls.functions())
    if (static_cast<int>(sig.fileIndex) == ctx.file && sig.decl)
      add(sig.decl->name.text, kFunction, functionHeader(sig), sig.decl->name.loc, std::max(sig.decl->endLoc.line, sig.decl->name.loc.line));
  const vm::Program& prog = decls.program();
  auto declared = [&](const std::string& name, lang::SymbolKind kind, int lspKind, const char* detail) {
    const lang::Symbol* sym = decls.find(name);
    if (sym && sym->kind == kind && static_cast<int>(sym->loc.file) == ctx.file) add(name, lspKind, detail, sym->loc, sym->loc.line);
  };
  for (const auto& a : prog.attributes) declared(a.name, lang::SymbolKind::Attribute, kEnum, "attribute");
  for (const auto& c : prog.colors) declared(c.name, lang::SymbolKind::Color, kConstant, "color");
  for (const auto& t : prog.globalTrsfNames) declared(t, lang::SymbolKind::Trsf, kVariable, "trsf");
  for (const auto& d : prog.devices) declared(d.name, lang::SymbolKind::Device, kModule, "device");
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return std::tie(a.loc.line, a.loc.col) < std::tie(b.loc.line, b.loc.col); });
  json out = json::array();
  for (auto& e : entries) out.push_back(std::move(e.symbol));
  return out;
}

}  // namespace labseq::cli::lsp
