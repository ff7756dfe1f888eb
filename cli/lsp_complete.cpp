#include "cli/lsp_complete.hpp"

#include <unordered_set>

#include "cli/lsp_text.hpp"
#include "devices/common/units.hpp"

namespace labseq::cli::lsp {

namespace {

using json = nlohmann::json;
using vm::ArgKind;

// LSP CompletionItemKind values.
enum ItemKind { kFunction = 3, kVariable = 6, kModule = 9, kProperty = 10, kUnit = 11, kKeyword = 14, kColor = 16, kEnumMember = 20, kOperator = 24 };

// The candidates, collected as views (the database's names outlive the request) and turned into
// CompletionItems at the end: a long list is cut to the ones that start with what is typed, at
// most kMaxItems, and marked incomplete so that the editor asks again as the word grows.
class Items {
 public:
  static constexpr std::size_t kMaxItems = 200;

  void add(std::string_view label, int kind, std::string_view detail = {}) {
    if (!seen_.insert(label).second) return;
    list_.push_back({label, kind, std::string(detail)});
  }
  // The database's functions, after what was added (a function's name is declared once, so only
  // the names added before need a look).
  void addFunctions(const std::vector<FunctionCandidates::Candidate>& functions) { functions_ = &functions; }
  json take(std::string_view prefix) {
    const std::size_t total = list_.size() + (functions_ ? functions_->size() : 0);
    const bool cut = total > kMaxItems;
    json items = json::array();
    auto fits = [&](std::string_view label) { return !cut || label.substr(0, prefix.size()) == prefix; };
    for (const auto& item : list_) {
      if (!fits(item.label)) continue;
      if (items.size() == kMaxItems) break;
      json j = {{"label", item.label}, {"kind", item.kind}};
      if (!item.detail.empty()) j["detail"] = item.detail;
      items.push_back(std::move(j));
    }
    if (functions_)
      for (const auto& f : *functions_) {
        if (items.size() == kMaxItems) break;
        if (!fits(f.label) || (!seen_.empty() && seen_.count(f.label))) continue;
        items.push_back({{"label", f.label}, {"kind", kFunction}, {"detail", f.detail}});
      }
    return {{"isIncomplete", cut}, {"items", std::move(items)}};
  }

 private:
  struct Item {
    std::string_view label;
    int kind;
    std::string detail;
  };
  std::vector<Item> list_;
  const std::vector<FunctionCandidates::Candidate>* functions_ = nullptr;
  std::unordered_set<std::string_view> seen_;
};

std::string functionDetail(const lang::FunctionSignature& sig) {
  std::string detail = "function";
  for (std::size_t i = 0; i < sig.params.size(); ++i)
    detail += (i ? ", " : " (") + sig.params[i].name + ": " + vm::argKindName(sig.params[i].kind) + (i + 1 == sig.params.size() ? ")" : "");
  return detail;
}

struct Names {
  const Context& ctx;
  FunctionCandidates& candidates;
  const vm::Program& program;
  const lang::ast::FunctionDecl* function;

  // The enclosing function's parameters of a kind (any kind when `kinds` is empty).
  void params(Items& items, std::initializer_list<std::string_view> kinds) const {
    if (!function) return;
    for (const auto& p : function->params) {
      bool fits = kinds.size() == 0;
      for (auto k : kinds) fits = fits || p.kind.text == k;
      if (fits) items.add(p.name.text, kVariable, "parameter: " + std::string(p.kind.text));
    }
  }
  void functions(Items& items) const {
    items.addFunctions(candidates.of(ctx.db));
  }
  void devices(Items& items) const {
    for (const auto& d : program.devices) items.add(d.name, kModule, "device");
    params(items, {"device"});
  }
  void transforms(Items& items) const {
    for (const auto& t : program.globalTrsfNames) items.add(t, kVariable, "trsf");
    params(items, {"trsf"});
    if (!function) return;
    // The function's own newtrsf transforms.
    for (const auto& st : function->body)
      if (st.command.text == "newtrsf" && !st.args.empty() && st.args[0].type == lang::ast::ArgType::Name)
        items.add(st.args[0].text, kVariable, "newtrsf");
  }
  void colors(Items& items) const {
    for (const auto& c : program.colors) items.add(c.name, kColor, "color");
    params(items, {"color"});
  }
  void attributes(Items& items) const {
    for (const auto& a : program.attributes) {
      std::string detail = "attribute in {";
      for (std::size_t i = 0; i < a.values.size(); ++i) detail += (i ? ", " : "") + a.values[i];
      items.add(a.name, kProperty, detail + "}");
    }
  }
  void values(Items& items, std::string_view attribute) const {
    int a = program.findAttribute(attribute);
    if (a < 0) return;
    for (const auto& v : program.attributes[a].values) items.add(v, kEnumMember, "value of " + std::string(attribute));
  }
  void frames(Items& items, std::string_view device) const {
    int d = program.findDevice(device);
    if (d < 0) return;
    for (const auto& f : program.devices[d].frames) items.add(f.name, kProperty, "frame of " + std::string(device));
  }
};

bool isNumberStart(std::string_view w) {
  std::size_t i = (!w.empty() && (w[0] == '-' || w[0] == '+')) ? 1 : 0;
  return i < w.size() && ((w[i] >= '0' && w[i] <= '9') || w[i] == '.');
}

void unitsFor(Items& items, units::Dimension dim) {
  for (const auto& u : units::kUnits)
    if (dim == units::Dimension::None || u.dim == dim) items.add(u.suffix, kUnit, units::dimensionName(u.dim));
}

// A position equation's terms joined by `*` are one argument: `a * b` counts once.
std::vector<std::string_view> arguments(const std::vector<std::string_view>& words, bool typingJoins) {
  std::vector<std::string_view> args;
  bool join = false;
  for (std::size_t i = 1; i < words.size(); ++i) {
    std::string_view w = words[i];
    if (join || (w.front() == '*' && !args.empty())) args.back() = std::string_view(args.back().data(), w.data() + w.size() - args.back().data());
    else args.push_back(w);
    join = w.back() == '*';
  }
  if (typingJoins && !args.empty()) args.pop_back();
  return args;
}

// What fits a parameter of the given kind.
void forKind(const Names& names, Items& items, const vm::ParamSpec* spec, ArgKind kind, std::string_view typing) {
  if (isNumberStart(typing)) return unitsFor(items, vm::dimensionOf(kind));
  switch (kind) {
    case ArgKind::Device: return names.devices(items);
    case ArgKind::Color: return names.colors(items);
    case ArgKind::Trsf:
    case ArgKind::TrsfValue: return names.transforms(items);
    case ArgKind::Poseq: {
      std::size_t dot = typing.rfind('.');
      if (dot != std::string_view::npos) {
        std::size_t b = dot;
        while (b > 0 && isNameChar(typing[b - 1])) --b;
        return names.frames(items, typing.substr(b, dot - b));
      }
      names.transforms(items);
      names.devices(items);
      items.add("inv", kFunction, "inv(term): the inverse of a transform or frame");
      return;
    }
    case ArgKind::Keyword:
      if (spec)
        for (const auto& k : spec->keywords) items.add(k, kKeyword);
      return;
    case ArgKind::ForceCtrl: return items.add("[CTRL,", kKeyword, "force-controlled axes and setpoints");
    case ArgKind::ForceAbort: return items.add("[ABORT,", kKeyword, "force/torque limits that stop the motion");
    default: return;
  }
}

// Arguments of a call: the callee's parameters from the `at`-th word on.
void callArguments(const Names& names, Items& items, std::string_view callee, std::size_t at, std::string_view typing) {
  const auto* sym = names.ctx.db.declarations().find(callee);
  if (!sym || sym->kind != lang::SymbolKind::Function) return;
  const auto& sig = names.ctx.db.declarations().functions()[sym->index];
  if (at < sig.params.size()) forKind(names, items, nullptr, sig.params[at].kind, typing);
}

void checkstate(const Names& names, Items& items, std::string_view typing) {
  std::size_t eq = typing.find('=');
  if (eq != std::string_view::npos) return names.values(items, typing.substr(0, eq));
  items.add("REQUIRES", kKeyword, "what must hold before the function runs");
  items.add("CHANGES", kKeyword, "what the function changes when it completes");
  names.attributes(items);
}

void inFunction(const Names& names, Items& items, const Cursor& c, bool typingJoins) {
  const auto& builtins = names.ctx.builtins;
  if (c.words.empty()) {
    for (const auto& lc : languageCommands()) items.add(lc.name, kKeyword, lc.syntax);
    for (const auto& b : builtins.all()) {
      const std::string& name = b.signature.name;
      std::size_t space = name.find(' ');
      if (space == std::string::npos) items.add(name, kKeyword, signatureLine(b.signature));
      else items.add(std::string_view(name).substr(0, space), kKeyword, "sub-commands");
    }
    items.add("end", kKeyword, "ends the function");
    return;
  }
  std::string_view cmd = c.words[0];
  std::vector<std::string_view> args = arguments(c.words, typingJoins);
  std::size_t at = args.size();  // the index of the argument being typed
  if (cmd == "checkstate") return checkstate(names, items, c.typing);
  if (cmd == "call") return at == 0 ? names.functions(items) : callArguments(names, items, args[0], at - 1, c.typing);
  if (cmd == "callif") {
    if (at == 0) return items.add("TRANS", kKeyword, "the norm of the translation"), items.add("ROT", kKeyword, "the rotation angle");
    if (at == 1) return names.transforms(items);
    if (at == 2) {
      for (const char* op : {"<", "<=", ">", ">="}) items.add(op, kOperator);
      return;
    }
    if (at == 3) return unitsFor(items, args[0] == "ROT" ? units::Dimension::Angle : units::Dimension::Length);
    if (at == 4) return names.functions(items);
    return callArguments(names, items, args[4], at - 5, c.typing);
  }
  if (cmd == "settrsf" || cmd == "newtrsf" || cmd == "multtrsf") {
    // A coordspec: x y z (lengths) then rx ry rz (angles), after the transform's name.
    if (isNumberStart(c.typing)) return unitsFor(items, at <= 3 ? units::Dimension::Length : units::Dimension::Angle);
    return cmd == "newtrsf" && at == 0 ? void() : names.transforms(items);
  }
  const vm::Signature* sig = nullptr;
  if (builtins.hasSubcommands(cmd)) {
    if (at == 0) {
      for (const auto& b : builtins.all())
        if (b.signature.name.size() > cmd.size() && b.signature.name.compare(0, cmd.size(), cmd) == 0 && b.signature.name[cmd.size()] == ' ')
          items.add(std::string_view(b.signature.name).substr(cmd.size() + 1), kKeyword, signatureLine(b.signature));
      return;
    }
    if (const auto* b = builtins.find(std::string(cmd) + " " + std::string(args[0]))) sig = &b->signature;
    --at;
  } else if (const auto* b = builtins.find(cmd)) {
    sig = &b->signature;
  }
  if (!sig) return;
  // Optional parameters left out: a clause argument starts with `[`.
  std::size_t p = 0, given = 0;
  for (; p < sig->params.size() && given < at; ++p) {
    const auto& spec = sig->params[p];
    bool clause = spec.kind == ArgKind::ForceCtrl || spec.kind == ArgKind::ForceAbort;
    if (spec.optional && clause && args[given].front() != '[') continue;  // left out
    ++given;
  }
  if (p >= sig->params.size()) return;
  if (sig->params[p].optional) {
    for (std::size_t q = p; q < sig->params.size(); ++q) {
      forKind(names, items, &sig->params[q], sig->params[q].kind, c.typing);
      if (!sig->params[q].optional) break;
    }
    return;
  }
  forKind(names, items, &sig->params[p], sig->params[p].kind, c.typing);
}

void topLevel(const Names& names, Items& items, const Cursor& c) {
  if (c.words.empty()) {
    for (const char* kw : {"attribute", "color", "trsf", "device", "function", "restrict"}) items.add(kw, kKeyword);
    return;
  }
  std::string_view kw = c.words[0];
  if (kw == "restrict") {
    if (c.words.size() == 1) return names.functions(items);
    return checkstate(names, items, c.typing);
  }
  if (isNumberStart(c.typing) && (kw == "trsf" || kw == "color")) return unitsFor(items, kw == "color" ? units::Dimension::Angle : units::Dimension::None);
  if (kw == "function" && c.words.size() >= 2 && c.typing.find(':') != std::string_view::npos) {
    for (const char* k : {"trsf", "device", "color", "length", "angle", "time", "force", "number"}) items.add(k, kKeyword, "parameter kind");
  }
}

void inDevice(const Names& names, Items& items, const Cursor& c) {
  if (c.words.empty()) {
    for (const char* key : {"station", "base", "frame"}) items.add(key, kKeyword, "device line");
    for (const auto& key : names.ctx.builtins.deviceKeys()) items.add(key, kKeyword, "device line");
    items.add("end", kKeyword, "ends the device block");
    return;
  }
  if (isNumberStart(c.typing)) unitsFor(items, units::Dimension::None);
}

}  // namespace

const std::vector<FunctionCandidates::Candidate>& FunctionCandidates::of(const Database& db) {
  if (db_ == &db && generation_ == db.declarationsGeneration()) return list_;
  list_.clear();
  for (const auto& sig : db.declarations().functions()) list_.push_back({std::string(sig.decl->name.text), functionDetail(sig)});
  db_ = &db;
  generation_ = db.declarationsGeneration();
  return list_;
}

json complete(const Context& ctx, uint32_t line0, uint32_t character, FunctionCandidates& functions) {
  std::string_view line = lineAt(ctx.text, line0);
  Cursor c = cursorAt(ctx.text, line0, byteColumn(line, character));
  Items items;
  if (c.inComment) return items.take({});
  Names names{ctx, functions, ctx.db.declarations().program(), functionAt(ctx, c.line1)};
  // The word being typed joins the argument before it when one of them has a `*` at the seam.
  bool typingJoins = (!c.typing.empty() && c.typing.front() == '*') || (!c.words.empty() && c.words.back().back() == '*');
  if (!c.typing.empty() && c.typing.back() == '*') return items.take({});
  switch (c.block) {
    case Block::Function: inFunction(names, items, c, typingJoins); break;
    case Block::Device: inDevice(names, items, c); break;
    case Block::Top: topLevel(names, items, c); break;
  }
  // The part of the word that an item replaces: the name after any `=`, `.`, `*` or `(`; after a
  // number, only its unit's letters.
  std::size_t from = c.typing.size();
  bool number = isNumberStart(c.typing);
  auto isLetter = [](char ch) { return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z'); };
  while (from > 0 && (number ? isLetter(c.typing[from - 1]) : isNameChar(c.typing[from - 1]))) --from;
  json list = items.take(c.typing.substr(from));
  if (number) {
    json range = {{"start", position(line0, utf16Column(line, c.typingColumn + from))}, {"end", position(line0, character)}};
    for (auto& item : list["items"]) item["textEdit"] = {{"range", range}, {"newText", item["label"]}};
  }
  return list;
}

}  // namespace labseq::cli::lsp
