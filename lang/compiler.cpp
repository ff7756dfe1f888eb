#include "lang/compiler.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace labseq::lang {

namespace {

using vm::ArgKind;
using vm::Operand;
using vm::Source;

std::string str(std::string_view s) { return std::string(s); }

// A value in SI units as a technician reads it: "2", "-5 s".
std::string quantityText(double v, ArgKind kind) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  const char* unit = "";
  switch (kind) {
    case ArgKind::Length: unit = " m"; break;
    case ArgKind::Angle: unit = " rad"; break;
    case ArgKind::Time: unit = " s"; break;
    case ArgKind::Force: unit = " N"; break;
    case ArgKind::Torque: unit = " Nm"; break;
    default: break;
  }
  return buf + std::string(unit);
}

std::string rangeText(const vm::Range& r, ArgKind kind) {
  std::string low = std::isinf(r.min) ? "" : (r.minOpen ? "greater than " : "at least ") + quantityText(r.min, kind);
  std::string high = std::isinf(r.max) ? "" : "at most " + quantityText(r.max, kind);
  return low.empty() ? high : high.empty() ? low : low + " and " + high;
}

class FunctionCompiler {
 public:
  FunctionCompiler(const FunctionSignature& sig, const Declarations& decls, const vm::Program& program,
                   const vm::BuiltinTable& builtins, Diagnostics& diags)
      : sig_(sig), decl_(*sig.decl), decls_(decls), program_(program), builtins_(builtins), diags_(diags) {}

  std::shared_ptr<vm::Function> run();

 private:
  struct Local {
    std::string_view name;
    uint32_t slot;
    Loc loc;
  };
  enum class NameKind { None, Trsf, Device, Color, Function, Attribute, Number };
  struct Resolved {
    NameKind kind = NameKind::None;
    Source source = Source::Const;
    uint32_t index = 0;
    ArgKind paramKind = ArgKind::Number;  // for parameters
    bool duplicated = false;              // an E-duplicate name: what is wrong with this use is not reported
  };

  void error(Loc loc, const char* code, std::string msg) { diags_.error(loc, code, std::move(msg)); ok_ = false; }
  // A use that does not fit a name defined twice: the E-duplicate stands for it.
  bool quietly() {
    ok_ = false;
    return false;
  }
  void statement(const ast::Statement& s, std::size_t index);
  void checkstate(const ast::Statement& s, std::size_t index);
  // Parses REQUIRES/CHANGES lists into `rule` (from a checkstate, or a `restrict` declaration).
  void conditions(const ast::Statement& s, vm::Rule& rule, bool restriction);
  void call(const ast::Statement& s, bool conditional);
  void trsfCommand(const ast::Statement& s);
  void builtin(const ast::Statement& s);
  Resolved resolve(const ast::Name& n) const;
  std::string describe(const Resolved& r) const;
  // Lowers args[pos..] to one operand of `spec`; advances pos. False (with a diagnostic) if it doesn't fit.
  // What lower() expects next: a view of a builtin's ParamSpec or of a callee's parameter.
  struct Expect {
    ArgKind kind;
    std::string_view label;
    bool optional = false;
    std::span<const std::string> keywords = {};
    int builtin = -1;    // a builtin's parameter (for its range): which builtin, which parameter
    std::size_t param = 0;
    explicit Expect(const vm::ParamSpec& p) : kind(p.kind), label(p.label), optional(p.optional), keywords(p.keywords) {}
    Expect(ArgKind k, std::string_view l) : kind(k), label(l) {}
  };
  bool lower(std::span<const ast::Arg> args, std::size_t& pos, const Expect& spec, Loc stmtEnd,
             std::string_view command);
  bool lowerScalar(const ast::Arg& a, ArgKind kind, std::string_view what);
  bool lowerName(const ast::Arg& a, ArgKind kind, std::string_view what);
  bool lowerPoseq(const ast::Arg& a);
  bool lowerForce(const ast::Arg& a, ArgKind kind);
  bool lowerCoordspec(std::span<const ast::Arg> args, std::size_t& pos, Loc where);
  void emit(vm::Op op, uint8_t a, uint16_t b, uint32_t c, uint32_t line, uint32_t col = 1) {
    fn_->code.push_back({op, a, b, c});
    fn_->lines.push_back(line);
    fn_->cols.push_back(static_cast<uint16_t>(std::min<uint32_t>(col, 65535)));
  }
  uint32_t constNumber(double v) { fn_->numbers.push_back(v); return static_cast<uint32_t>(fn_->numbers.size() - 1); }
  uint32_t constString(std::string_view s) { fn_->strings.emplace_back(s); return static_cast<uint32_t>(fn_->strings.size() - 1); }
  void op(Source src, ArgKind kind, uint32_t index, uint8_t extra = 0) { fn_->operands.push_back({src, kind, extra, 0, index}); }

  const FunctionSignature& sig_;
  const ast::FunctionDecl& decl_;
  const Declarations& decls_;
  const vm::Program& program_;
  const vm::BuiltinTable& builtins_;
  Diagnostics& diags_;
  vm::Function* fn_ = nullptr;  // the thread's scratch function, copied out when done
  std::vector<Local> locals_;
  int speedDepth_ = 0;
  std::vector<Loc> pushes_;
  bool ok_ = true;
  bool sawCommand_ = false;
};

// Functions are compiled into one reused Function per thread and then copied out: the copy's
// pools are allocated once at their exact sizes, where growing them in place would reallocate
// each of them a few times for every function.
vm::Function& scratchFunction() {
  static thread_local vm::Function f;
  static_assert(sizeof(vm::Function) == 440, "a member was added to vm::Function: empty it here too");
  f.name.clear();
  f.file.clear();
  f.line = 0;
  f.params.clear();
  f.code.clear();
  f.lines.clear();
  f.cols.clear();
  f.operands.clear();
  f.numbers.clear();
  f.trsfConsts.clear();
  f.strings.clear();
  f.poseFactors.clear();
  f.poseqs.clear();
  f.forceSpecs.clear();
  f.localTrsfNames.clear();
  f.callees.clear();
  f.hasRule = false;
  f.rule.requires_.clear();
  f.rule.changes.clear();
  return f;
}

std::shared_ptr<vm::Function> FunctionCompiler::run() {
  fn_ = &scratchFunction();
  fn_->name = str(decl_.name.text);
  fn_->file = sig_.file;
  fn_->line = decl_.name.loc.line;
  fn_->params = sig_.params;
  ok_ = sig_.paramsOk;
  if (decl_.headerBroken) return nullptr;  // its syntax error is reported; its parameters are not known
  bool ownCheckstate = !decl_.body.empty() && decl_.body[0].command.text == "checkstate";
  if (!ownCheckstate && !decls_.restrictionsOf(sig_.index).empty()) {
    // Restrictions on a function without checkstate give it one, tested before its first statement.
    vm::Rule rule;
    for (const ast::Statement* r : decls_.restrictionsOf(sig_.index)) conditions(*r, rule, true);
    fn_->hasRule = true;
    fn_->rule = std::move(rule);
    emit(vm::Op::CHECKSTATE, 0, 0, 0, decl_.name.loc.line, decl_.name.loc.col);
  }
  for (std::size_t i = 0; i < decl_.body.size(); ++i) statement(decl_.body[i], i);
  if (speedDepth_ > 0) {
    auto& d = diags_.add(Severity::Error, decl_.endLoc, "E-speed",
                         "function '" + fn_->name + "' ends with " + std::to_string(speedDepth_) +
                             " pushspeed without popspeed: the speed would stay changed after it");
    d.notes.push_back({pushes_.back(), "unbalanced pushspeed here"});
    ok_ = false;
  }
  emit(vm::Op::RET, 0, 0, 0, decl_.endLoc.line);
  if (!ok_) return nullptr;
  return std::make_shared<vm::Function>(*fn_);
}

FunctionCompiler::Resolved FunctionCompiler::resolve(const ast::Name& n) const {
  Resolved r;
  for (std::size_t i = 0; i < sig_.params.size(); ++i)
    if (sig_.params[i].name == n.text) {
      r.source = Source::Param;
      r.index = static_cast<uint32_t>(i);
      r.paramKind = sig_.params[i].kind;
      switch (r.paramKind) {
        case ArgKind::Trsf: r.kind = NameKind::Trsf; break;
        case ArgKind::Device: r.kind = NameKind::Device; break;
        case ArgKind::Color: r.kind = NameKind::Color; break;
        default: r.kind = NameKind::Number; break;
      }
      return r;
    }
  for (const auto& l : locals_)
    if (l.name == n.text) return {NameKind::Trsf, Source::LocalTrsf, l.slot, ArgKind::Trsf, false};
  if (const Symbol* s = decls_.find(n.text)) {
    const bool dup = s->duplicated;
    switch (s->kind) {
      case SymbolKind::Trsf: return {NameKind::Trsf, Source::GlobalTrsf, s->index, ArgKind::Trsf, dup};
      case SymbolKind::Device: return {NameKind::Device, Source::Const, s->index, ArgKind::Device, dup};
      case SymbolKind::Color: return {NameKind::Color, Source::Const, s->index, ArgKind::Color, dup};
      case SymbolKind::Function: return {NameKind::Function, Source::Const, s->index, ArgKind::Number, dup};
      case SymbolKind::Attribute: return {NameKind::Attribute, Source::Const, s->index, ArgKind::Number, dup};
    }
  }
  return r;
}

std::string FunctionCompiler::describe(const Resolved& r) const {
  std::string prefix = r.source == Source::Param ? "parameter of kind " : "";
  switch (r.kind) {
    case NameKind::Trsf: return r.source == Source::Param ? "a trsf parameter" : "a transform";
    case NameKind::Device: return r.source == Source::Param ? "a device parameter" : "a device";
    case NameKind::Color: return r.source == Source::Param ? "a color parameter" : "a color";
    case NameKind::Function: return "a function";
    case NameKind::Attribute: return "an attribute";
    case NameKind::Number: return std::string("a ") + argKindName(r.paramKind) + " parameter";
    case NameKind::None: return "unknown";
  }
  return "unknown";
}

void FunctionCompiler::statement(const ast::Statement& s, std::size_t index) {
  std::string_view cmd = s.command.text;
  if (cmd == "checkstate") return checkstate(s, index);
  if (cmd == "call") return call(s, false);
  if (cmd == "callif") return call(s, true);
  if (cmd == "settrsf" || cmd == "newtrsf" || cmd == "multtrsf") return trsfCommand(s);
  builtin(s);
}

void FunctionCompiler::checkstate(const ast::Statement& s, std::size_t index) {
  if (fn_->hasRule) {
    error(s.command.loc, "E-checkstate", "a function has at most one checkstate");
    return;
  }
  if (index != 0 || sawCommand_) {
    error(s.command.loc, "E-checkstate", "checkstate must be the first statement of its function, before anything moves");
  }
  vm::Rule rule;
  conditions(s, rule, false);
  for (const ast::Statement* r : decls_.restrictionsOf(sig_.index)) conditions(*r, rule, true);
  fn_->hasRule = true;
  fn_->rule = std::move(rule);
  emit(vm::Op::CHECKSTATE, 0, 0, 0, s.command.loc.line, s.command.loc.col);
}

void FunctionCompiler::conditions(const ast::Statement& s, vm::Rule& rule, bool restriction) {
  int section = -1;  // 0 = REQUIRES, 1 = CHANGES
  bool sawRequires = false, sawChanges = false;
  const char* what = restriction ? "restrict" : "checkstate";
  for (const auto& a : s.args) {
    if (a.isPlainName() && (a.plainName().text == "REQUIRES" || a.plainName().text == "CHANGES")) {
      bool req = a.plainName().text == "REQUIRES";
      if ((req && sawRequires) || (!req && sawChanges)) error(a.loc, "E-checkstate", str(a.plainName().text) + " appears twice");
      if (req && sawChanges) error(a.loc, "E-checkstate", "REQUIRES comes before CHANGES");
      (req ? sawRequires : sawChanges) = true;
      section = req ? 0 : 1;
      continue;
    }
    if (a.type != ast::ArgType::Assign || a.assign().isQuantity) {
      error(a.loc, "E-checkstate", "expected attribute=value after REQUIRES or CHANGES");
      continue;
    }
    const ast::Assign& assign = a.assign();
    if (section < 0) {
      error(a.loc, "E-checkstate", "write REQUIRES or CHANGES before the attribute list");
      continue;
    }
    const Symbol* sym = decls_.find(assign.key.text);
    if (sym && sym->kind != SymbolKind::Attribute) {
      if (sym->duplicated) {
        quietly();
        continue;
      }
      error(assign.key.loc, "E-kind", "'" + str(assign.key.text) + "' is a " + symbolKindName(sym->kind) + ", not an attribute");
      continue;
    }
    if (!sym) {
      std::vector<std::string> names;
      for (auto& at : program_.attributes) names.push_back(at.name);
      error(assign.key.loc, "E-unknown-attribute",
            "unknown attribute '" + str(assign.key.text) + "'" + suggest(assign.key.text, names));
      continue;
    }
    const vm::Attribute& attr = program_.attributes[sym->index];
    auto v = std::find(attr.values.begin(), attr.values.end(), assign.valueName.text);
    if (v == attr.values.end()) {
      if (sym->duplicated) {
        quietly();
        continue;
      }
      std::string domain;
      for (auto& x : attr.values) domain += (domain.empty() ? "" : ", ") + x;
      error(assign.valueName.loc, "E-unknown-value",
            "'" + str(assign.valueName.text) + "' is not a value of attribute '" + attr.name + "' {" + domain + "}" +
                suggest(assign.valueName.text, attr.values));
      continue;
    }
    auto& list = section == 0 ? rule.requires_ : rule.changes;
    auto pair = std::make_pair(static_cast<uint16_t>(sym->index), static_cast<uint16_t>(v - attr.values.begin()));
    auto same = std::find_if(list.begin(), list.end(), [&](auto& p) { return p.first == pair.first; });
    if (same != list.end()) {
      // A restriction may repeat what the checkstate says, but not contradict it.
      if (!restriction || same->second != pair.second)
        error(assign.key.loc, "E-checkstate",
              restriction ? "restrict " + fn_->name + ": " + attr.name + "=" + attr.values[pair.second] + " contradicts " + attr.name + "=" +
                                attr.values[same->second] + " already in its " + (section == 0 ? "REQUIRES" : "CHANGES")
                          : "attribute '" + attr.name + "' is listed twice in " + (section == 0 ? "REQUIRES" : "CHANGES"));
      continue;
    }
    list.push_back(pair);
  }
  // Either list may be left out (Table I): no REQUIRES is no requirement, no CHANGES no change.
  if (!sawRequires && !sawChanges) error(s.command.loc, "E-checkstate", std::string(what) + " needs REQUIRES and/or CHANGES");
}

void FunctionCompiler::call(const ast::Statement& s, bool conditional) {
  sawCommand_ = true;
  auto args = s.args;
  std::size_t pos = 0;
  uint32_t opStart = static_cast<uint32_t>(fn_->operands.size());
  std::string_view cmd = conditional ? "callif" : "call";
  if (conditional) {
    // callif TRANS|ROT <trsf> <op> <limit> <name> [args]
    if (args.size() < 5) {
      error(s.command.loc, "E-arity", "callif takes TRANS|ROT <trsf> <op> <limit> <function> [arguments]");
      return;
    }
    bool rot = false;
    if (!args[0].isPlainName() || (args[0].plainName().text != "TRANS" && args[0].plainName().text != "ROT")) {
      error(args[0].loc, "E-callif", "callif starts with TRANS (distance of the translation) or ROT (rotation angle)");
      return;
    }
    rot = args[0].plainName().text == "ROT";
    if (!lowerName(args[1], ArgKind::Trsf, "the transform to test")) return;
    if (args[2].type != ast::ArgType::Compare) {
      error(args[2].loc, "E-callif", "expected a comparison < <= > >= after the transform");
      return;
    }
    uint8_t extra = static_cast<uint8_t>((rot ? 1 : 0) | (static_cast<uint8_t>(args[2].cmp) << 1));
    ArgKind limitKind = rot ? ArgKind::Angle : ArgKind::Length;
    if (!lowerScalar(args[3], limitKind, rot ? "the rotation limit" : "the translation limit")) return;
    fn_->operands.back().extra = extra;
    pos = 4;
  }
  if (pos >= args.size() || !args[pos].isPlainName()) {
    error(pos < args.size() ? args[pos].loc : s.command.loc, "E-arity", str(cmd) + " needs the name of a function");
    return;
  }
  const ast::Name& target = args[pos].plainName();
  const Symbol* sym = decls_.find(target.text);
  if (sym && sym->kind != SymbolKind::Function && sym->duplicated) {
    quietly();
    return;
  }
  if (!sym || sym->kind != SymbolKind::Function) {
    std::vector<std::string> names;
    for (auto& f : decls_.functions()) names.emplace_back(f.decl->name.text);
    error(target.loc, "E-unknown-function",
          sym ? "'" + str(target.text) + "' is a " + symbolKindName(sym->kind) + ", not a function"
              : "unknown function '" + str(target.text) + "'" + suggest(target.text, names));
    return;
  }
  const FunctionSignature& callee = decls_.functions()[sym->index];
  if (callee.decl->headerBroken) {
    ok_ = false;  // its parameters are not known: its header's syntax error says enough
    return;
  }
  ++pos;
  std::size_t given = args.size() - pos;
  if (given != callee.params.size()) {
    if (sym->duplicated) {
      quietly();
      return;
    }
    error(given ? args[pos].loc : target.loc, "E-arity",
          "function '" + str(target.text) + "' takes " + std::to_string(callee.params.size()) + " argument" +
              (callee.params.size() == 1 ? "" : "s") + ", given " + std::to_string(given));
    return;
  }
  for (const auto& p : callee.params) {
    if (!lower(args, pos, Expect(p.kind, p.name), s.command.loc, target.text)) return;
  }
  uint32_t argc = static_cast<uint32_t>(fn_->operands.size() - opStart) - (conditional ? 2u : 0u);
  fn_->callees.push_back(sym->index);
  emit(conditional ? vm::Op::CALLIF : vm::Op::CALL, static_cast<uint8_t>(argc), static_cast<uint16_t>(sym->index), opStart, s.command.loc.line, s.command.loc.col);
}

void FunctionCompiler::trsfCommand(const ast::Statement& s) {
  sawCommand_ = true;
  std::string_view cmd = s.command.text;
  auto args = s.args;
  uint32_t opStart = static_cast<uint32_t>(fn_->operands.size());
  if (args.empty() || !args[0].isPlainName()) {
    error(s.command.loc, "E-arity", str(cmd) + " needs a transform name first");
    return;
  }
  const ast::Name& name = args[0].plainName();
  std::size_t pos = 1;
  if (cmd == "newtrsf") {
    if (Resolved r = resolve(name); r.kind != NameKind::None) {
      error(name.loc, "E-shadow", "newtrsf '" + str(name.text) + "' would hide " + describe(r) + " of that name");
      return;
    }
    if (!lowerCoordspec(args, pos, s.command.loc)) return;
    if (pos != args.size()) {
      error(args[pos].loc, "E-arity", "newtrsf takes a name and six values x y z rx ry rz");
      return;
    }
    uint32_t slot = static_cast<uint32_t>(fn_->localTrsfNames.size());
    if (slot >= 64) {
      error(name.loc, "E-limit", "a function has at most 64 newtrsf transforms");
      return;
    }
    fn_->localTrsfNames.emplace_back(name.text);
    locals_.push_back({name.text, slot, name.loc});
    fn_->operands.insert(fn_->operands.begin() + opStart, Operand{Source::LocalTrsf, ArgKind::Trsf, 0, 0, slot});
    emit(vm::Op::SETTRSF, 0, 0, opStart, s.command.loc.line);
    return;
  }
  if (!lowerName(args[0], ArgKind::Trsf, "the transform to set")) return;
  if (cmd == "settrsf") {
    if (!lower(args, pos, Expect(ArgKind::TrsfValue, "coordspec or transform"), s.command.loc, cmd)) return;
  } else {
    if (pos >= args.size()) {
      error(s.command.loc, "E-arity", "multtrsf takes two transforms: multtrsf a b sets a to a * b");
      return;
    }
    if (!lowerName(args[pos], ArgKind::Trsf, "the second transform")) return;
    ++pos;
  }
  if (pos != args.size()) {
    error(args[pos].loc, "E-arity", "too many arguments for " + str(cmd));
    return;
  }
  emit(cmd == "settrsf" ? vm::Op::SETTRSF : vm::Op::MULTTRSF, 0, 0, opStart, s.command.loc.line);
}

void FunctionCompiler::builtin(const ast::Statement& s) {
  sawCommand_ = true;
  std::string_view word = s.command.text;
  std::size_t pos = 0;
  int index = builtins_.indexOf(word);
  if (index < 0 && builtins_.hasSubcommands(word)) {
    std::string_view sub = !s.args.empty() && s.args[0].isPlainName() ? s.args[0].plainName().text : std::string_view();
    index = sub.empty() ? -1 : builtins_.indexOf(word, sub);
    if (index < 0) {
      std::vector<std::string> subs;
      for (const auto& b : builtins_.all())
        if (b.signature.name.size() > word.size() && b.signature.name.starts_with(word) && b.signature.name[word.size()] == ' ')
          subs.push_back(b.signature.name.substr(word.size() + 1));
      std::string list;
      for (auto& x : subs) list += (list.empty() ? "" : ", ") + x;
      if (sub.empty())
        error(s.command.loc, "E-arity", str(word) + " needs a sub-command: " + list);
      else
        error(s.args[0].loc, "E-unknown-command", "unknown sub-command '" + str(word) + " " + str(sub) + "' (known: " + list + ")" + suggest(sub, subs));
      return;
    }
    pos = 1;
  }
  if (index < 0) {
    if (const Symbol* sym = decls_.find(word); sym && sym->kind == SymbolKind::Function) {
      error(s.command.loc, "E-unknown-command", "unknown command '" + str(word) + "' (did you mean 'call " + str(word) + "'?)");
      return;
    }
    // `end` is here for `End`: a keyword written with a capital is a command word to the parser.
    std::vector<std::string> names{"checkstate", "call", "callif", "settrsf", "newtrsf", "multtrsf", "end"};
    for (const auto& b : builtins_.all()) names.push_back(b.signature.name.substr(0, b.signature.name.find(' ')));
    error(s.command.loc, "E-unknown-command", "unknown command '" + str(word) + "'" + suggest(word, names));
    return;
  }
  const vm::Builtin& b = builtins_.at(static_cast<uint16_t>(index));
  uint32_t opStart = static_cast<uint32_t>(fn_->operands.size());
  // Balance is counted even when the arguments are wrong, so one mistake is reported once.
  if (b.signature.flags & vm::kPushSpeed) {
    ++speedDepth_;
    pushes_.push_back(s.command.loc);
  }
  if (b.signature.flags & vm::kPopSpeed) {
    if (speedDepth_ == 0) {
      error(s.command.loc, "E-speed", "popspeed without a pushspeed before it in this function");
      return;
    }
    --speedDepth_;
    pushes_.pop_back();
  }
  std::string_view name = b.signature.name;
  for (std::size_t i = 0; i < b.signature.params.size(); ++i) {
    Expect spec(b.signature.params[i]);
    spec.builtin = index;
    spec.param = i;
    if (!lower(s.args, pos, spec, s.command.loc, name)) return;
  }
  if (pos < s.args.size()) {
    std::size_t required = static_cast<std::size_t>(std::count_if(b.signature.params.begin(), b.signature.params.end(), [](auto& p) { return !p.optional; }));
    error(s.args[pos].loc, "E-arity", "too many arguments: " + str(name) + " takes " + std::to_string(required) +
                                          (required == b.signature.params.size() ? "" : " to " + std::to_string(b.signature.params.size())));
    return;
  }
  emit(vm::Op::BUILTIN, static_cast<uint8_t>(fn_->operands.size() - opStart), static_cast<uint16_t>(index), opStart, s.command.loc.line, s.command.loc.col);
}

bool FunctionCompiler::lower(std::span<const ast::Arg> args, std::size_t& pos, const Expect& spec, Loc stmt,
                             std::string_view command) {
  auto missing = [&] {
    Loc at = args.empty() ? stmt : args.back().loc;
    if (!args.empty()) at.col += at.len, at.len = 1;
    error(at, "E-arity", str(command) + " is missing its " + str(spec.label) + " (" + argKindName(spec.kind) + ")");
    return false;
  };
  if (pos >= args.size()) {
    if (spec.optional) return true;
    return missing();
  }
  const ast::Arg& a = args[pos];
  switch (spec.kind) {
    case ArgKind::Coordspec:
      return lowerCoordspec(args, pos, stmt);
    case ArgKind::TrsfValue:
      if (a.type == ast::ArgType::Quantity) return lowerCoordspec(args, pos, stmt);
      ++pos;
      return lowerName(a, ArgKind::Trsf, spec.label);
    case ArgKind::ForceCtrl:
    case ArgKind::ForceAbort: {
      std::string_view head = spec.kind == ArgKind::ForceCtrl ? std::string_view("CTRL") : std::string_view("ABORT");
      if (a.type != ast::ArgType::Clause || a.text != head) {
        if (spec.optional) return true;
        error(a.loc, "E-arity", str(command) + " expects [" + str(head) + ", ...] here");
        return false;
      }
      ++pos;
      return lowerForce(a, spec.kind);
    }
    case ArgKind::Keyword: {
      if (!a.isPlainName()) {
        if (spec.optional) return true;
        error(a.loc, "E-kind", str(command) + " expects one of its words here");
        return false;
      }
      auto it = std::find(spec.keywords.begin(), spec.keywords.end(), a.plainName().text);
      if (it == spec.keywords.end()) {
        std::string list;
        for (auto& k : spec.keywords) list += (list.empty() ? "" : "|") + k;
        error(a.loc, "E-kind", "expected " + list + " for the " + str(spec.label) + ", found '" + str(a.plainName().text) + "'");
        return false;
      }
      op(Source::Const, ArgKind::Keyword, static_cast<uint32_t>(it - spec.keywords.begin()));
      ++pos;
      return true;
    }
    case ArgKind::String:
      if (a.type != ast::ArgType::String) {
        if (spec.optional) return true;
        error(a.loc, "E-kind", str(command) + " expects a \"text\" for its " + str(spec.label));
        return false;
      }
      op(Source::Const, ArgKind::String, constString(a.text));
      ++pos;
      return true;
    case ArgKind::Symbol:
      if (!a.isPlainName()) {
        error(a.loc, "E-kind", str(command) + " expects a name for its " + str(spec.label));
        return false;
      }
      op(Source::Const, ArgKind::Symbol, constString(a.plainName().text));
      ++pos;
      return true;
    case ArgKind::Poseq:
      ++pos;
      return lowerPoseq(a);
    case ArgKind::Device:
    case ArgKind::Color:
    case ArgKind::Trsf:
      ++pos;
      return lowerName(a, spec.kind, spec.label);
    default:
      if (spec.optional && a.type != ast::ArgType::Quantity) return true;
      ++pos;
      if (!lowerScalar(a, spec.kind, spec.label)) return false;
      // A constant the builtin would refuse whatever the state is refused here, before anything moves.
      if (a.type != ast::ArgType::Quantity || spec.builtin < 0) return true;
      if (const vm::Range* range = builtins_.range(static_cast<uint16_t>(spec.builtin), spec.param); range && !range->contains(a.number)) {
        error(a.loc, "E-range", str(command) + ": the " + str(spec.label) + " must be " + rangeText(*range, spec.kind) +
                                    ", found " + quantityText(a.number, spec.kind));
        return false;
      }
      return true;
  }
}

bool FunctionCompiler::lowerScalar(const ast::Arg& a, ArgKind kind, std::string_view what) {
  Dimension want = vm::dimensionOf(kind);
  if (a.type == ast::ArgType::Quantity) {
    if (!quantityFits(a.quantity(), want)) {
      error(a.loc, "E-unit", quantityMismatch(a.quantity(), want, what));
      return false;
    }
    op(Source::Const, kind, constNumber(a.quantity().value));
    return true;
  }
  if (a.isPlainName()) {
    Resolved r = resolve(a.plainName());
    if (r.source == Source::Param && r.paramKind == kind) {
      op(Source::Param, kind, r.index);
      return true;
    }
    if (r.kind == NameKind::None) {
      error(a.loc, "E-unknown-name", "unknown name '" + str(a.plainName().text) + "' where " + str(what) + " (" + withArticle(argKindName(kind)) + ") is expected");
      return false;
    }
    if (r.duplicated) return quietly();
    error(a.loc, "E-kind", "'" + str(a.plainName().text) + "' is " + describe(r) + ", but " + str(what) + " must be " + withArticle(argKindName(kind)));
    return false;
  }
  error(a.loc, "E-kind", str(what) + " must be " + withArticle(argKindName(kind)));
  return false;
}

bool FunctionCompiler::lowerName(const ast::Arg& a, ArgKind kind, std::string_view what) {
  if (!a.isPlainName()) {
    error(a.loc, "E-kind", str(what) + " must be the name of " + withArticle(argKindName(kind)));
    return false;
  }
  const ast::Name& n = a.plainName();
  Resolved r = resolve(n);
  NameKind want = kind == ArgKind::Trsf ? NameKind::Trsf : kind == ArgKind::Device ? NameKind::Device : NameKind::Color;
  if (r.kind == want) {
    op(r.source, kind, r.index);
    return true;
  }
  if (r.kind == NameKind::None) {
    std::vector<std::string> names;
    auto& p = program_;
    if (want == NameKind::Trsf) { names = p.globalTrsfNames; for (auto& l : locals_) names.emplace_back(l.name); }
    if (want == NameKind::Device) for (auto& d : p.devices) names.push_back(d.name);
    if (want == NameKind::Color) for (auto& c : p.colors) names.push_back(c.name);
    const char* code = want == NameKind::Trsf ? "E-unknown-trsf" : want == NameKind::Device ? "E-unknown-device" : "E-unknown-color";
    error(n.loc, code, std::string("unknown ") + (want == NameKind::Trsf ? "transform" : argKindName(kind)) + " '" + str(n.text) + "'" + suggest(n.text, names));
    return false;
  }
  if (r.duplicated) return quietly();
  error(n.loc, "E-kind", "'" + str(n.text) + "' is " + describe(r) + ", but " + str(what) + " must be " + withArticle(argKindName(kind)));
  return false;
}

bool FunctionCompiler::lowerPoseq(const ast::Arg& a) {
  // A bare name is a position equation of one plain factor.
  const ast::Factor single{a.plainName(), {}, false};
  std::span<const ast::Factor> factors = a.type == ast::ArgType::Name ? std::span<const ast::Factor>(&single, 1) : a.factors();
  if (a.type != ast::ArgType::Product && a.type != ast::ArgType::Name) {
    error(a.loc, "E-kind", "expected a position equation such as centrifuge * disp * lidgrip");
    return false;
  }
  vm::Poseq pq{static_cast<uint32_t>(fn_->poseFactors.size()), 0};
  for (const auto& f : factors) {
    Resolved r = resolve(f.name);
    vm::PoseFactor pf{};
    pf.inverse = f.inverse;
    pf.source = r.source;
    pf.index = r.index;
    if (!f.member.text.empty()) {
      if (r.kind != NameKind::Device) {
        if (r.duplicated) return quietly();
        error(f.name.loc, "E-kind", "'" + str(f.name.text) + "." + str(f.member.text) + "': only a device has named frames");
        return false;
      }
      pf.kind = vm::PoseFactor::Kind::DeviceFrame;
      if (r.source == Source::Const) {
        const vm::Device& dev = program_.devices[r.index];
        auto it = std::find_if(dev.frames.begin(), dev.frames.end(), [&](auto& fr) { return fr.name == f.member.text; });
        if (it == dev.frames.end()) {
          if (r.duplicated) return quietly();
          std::vector<std::string> names;
          for (auto& fr : dev.frames) names.push_back(fr.name);
          error(f.member.loc, "E-unknown-frame", "device '" + dev.name + "' has no frame '" + str(f.member.text) + "'" + suggest(f.member.text, names));
          return false;
        }
        pf.frame = static_cast<uint32_t>(it - dev.frames.begin());
      } else {
        pf.frame = constString(f.member.text);  // a device parameter: looked up when evaluated
      }
    } else if (r.kind == NameKind::Device) {
      pf.kind = vm::PoseFactor::Kind::Device;
    } else if (r.kind == NameKind::Trsf) {
      pf.kind = vm::PoseFactor::Kind::Trsf;
    } else if (r.kind == NameKind::None) {
      std::vector<std::string> names = program_.globalTrsfNames;
      for (auto& l : locals_) names.emplace_back(l.name);
      for (auto& d : program_.devices) names.push_back(d.name);
      for (auto& p : sig_.params)
        if (p.kind == ArgKind::Trsf || p.kind == ArgKind::Device) names.push_back(p.name);
      error(f.name.loc, "E-unknown-name", "unknown name '" + str(f.name.text) + "' in a position equation (expected a transform or a device)" +
                                              suggest(f.name.text, names));
      return false;
    } else {
      if (r.duplicated) return quietly();
      error(f.name.loc, "E-kind", "'" + str(f.name.text) + "' is " + describe(r) + "; a position equation multiplies transforms and devices");
      return false;
    }
    fn_->poseFactors.push_back(pf);
  }
  pq.count = static_cast<uint32_t>(fn_->poseFactors.size()) - pq.first;
  fn_->poseqs.push_back(pq);
  op(Source::Const, ArgKind::Poseq, static_cast<uint32_t>(fn_->poseqs.size() - 1));
  return true;
}

bool FunctionCompiler::lowerForce(const ast::Arg& a, ArgKind kind) {
  static const char* axes[6] = {"fx", "fy", "fz", "tx", "ty", "tz"};
  ForceSpec spec;
  bool ctrl = kind == ArgKind::ForceCtrl;
  if (a.clauseItems().empty()) {
    error(a.loc, "E-force", std::string(ctrl ? "[CTRL, ...] needs at least one axis, e.g. [CTRL,fz=-5N]" : "[ABORT, ...] needs at least one limit, e.g. [ABORT,fz=15N]"));
    return false;
  }
  for (const auto& item : a.clauseItems()) {
    std::string_view key = item.key.text;
    int axis = -1;
    for (int i = 0; i < 6; ++i)
      if (key == axes[i]) axis = i;
    bool norm = !ctrl && (key == "f" || key == "t");
    if (axis < 0 && !norm) {
      error(item.key.loc, "E-force", "unknown axis '" + str(key) + "' (known: fx fy fz tx ty tz" + (ctrl ? "" : " f t") + ")");
      return false;
    }
    bool torque = axis >= 3 || key == "t";
    Dimension want = torque ? Dimension::Torque : Dimension::Force;
    if (!quantityFits(item.valueQty, want)) {
      error(item.valueQty.loc, "E-unit", quantityMismatch(item.valueQty, want, str(key)));
      return false;
    }
    double v = item.valueQty.value;
    if (!ctrl && v <= 0) {
      error(item.valueQty.loc, "E-force", "an abort limit must be greater than zero");
      return false;
    }
    uint8_t& mask = ctrl ? spec.ctrlMask : spec.abortMask;
    if (axis >= 0 && (mask & (1u << axis))) {
      error(item.key.loc, "E-force", "axis '" + str(key) + "' is given twice");
      return false;
    }
    if (axis >= 0) {
      mask = static_cast<uint8_t>(mask | (1u << axis));
      (ctrl ? spec.setpoint : spec.limit)[axis] = v;
    } else if (key == "f") {
      spec.forceNormLimit = v;
    } else {
      spec.torqueNormLimit = v;
    }
  }
  fn_->forceSpecs.push_back(spec);
  op(Source::Const, kind, static_cast<uint32_t>(fn_->forceSpecs.size() - 1));
  return true;
}

bool FunctionCompiler::lowerCoordspec(std::span<const ast::Arg> args, std::size_t& pos, Loc where) {
  ast::Quantity q[6];
  std::size_t n = 0, start = pos;
  while (pos < args.size() && args[pos].type == ast::ArgType::Quantity && n < 6) q[n++] = args[pos++].quantity();
  Eigen::Isometry3d pose;
  if (!coordspecToIsometry({q, n}, start < args.size() ? args[start].loc : where, pose, diags_)) {
    ok_ = false;
    return false;
  }
  fn_->trsfConsts.push_back(pose);
  op(Source::Const, ArgKind::Coordspec, static_cast<uint32_t>(fn_->trsfConsts.size() - 1));
  return true;
}

}  // namespace

std::shared_ptr<vm::Function> compileFunction(const FunctionSignature& sig, const Declarations& decls, const vm::Program& program,
                                              const vm::BuiltinTable& builtins, Diagnostics& diags) {
  return FunctionCompiler(sig, decls, program, builtins, diags).run();
}

void checkCallGraph(const Declarations& decls, const std::vector<std::vector<uint32_t>>& graph, Diagnostics& diags) {
  // Iterative DFS with colors; a back edge closes a cycle, reported at the function it returns to.
  const auto& fns = decls.functions();
  const std::size_t n = graph.size();
  std::vector<uint8_t> color(n, 0);
  std::vector<uint32_t> path;
  std::vector<std::pair<uint32_t, std::size_t>> stack;
  for (uint32_t root = 0; root < n; ++root) {
    if (color[root]) continue;
    stack.push_back({root, 0});
    color[root] = 1;
    path.push_back(root);
    while (!stack.empty()) {
      uint32_t fn = stack.back().first;
      std::size_t next = stack.back().second++;
      if (next < graph[fn].size()) {
        uint32_t c = graph[fn][next];
        if (color[c] == 1) {
          std::string cycle;
          for (auto it = std::find(path.begin(), path.end(), c); it != path.end(); ++it) cycle += std::string(fns[*it].decl->name.text) + " -> ";
          cycle += std::string(fns[c].decl->name.text);
          diags.error(fns[c].decl->name.loc, "E-recursion", "recursion is not allowed: " + cycle);
        } else if (color[c] == 0) {
          color[c] = 1;
          path.push_back(c);
          stack.push_back({c, 0});
        }
      } else {
        color[fn] = 2;
        path.pop_back();
        stack.pop_back();
      }
    }
  }
}

}  // namespace labseq::lang
