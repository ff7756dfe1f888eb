#include "lang/statecheck.hpp"

#include <algorithm>
#include <bit>

namespace labseq::lang {

namespace {

constexpr int kMaxInline = 64;  // no recursion exists (checked); this only bounds a hostile input

std::string valueList(const vm::Attribute& a, ValueSet set) {
  std::string s;
  for (std::size_t i = 0; i < a.values.size(); ++i)
    if (set & (1ull << i)) s += (s.empty() ? "" : " or ") + a.values[i];
  if (set & kUnknownBit) s += (s.empty() ? "" : " or ") + std::string("unknown");
  return s;
}

}  // namespace

StateChecker::StateChecker(const vm::Program& program, const Declarations* decls)
    : program_(program), decls_(decls), called_(program.functions.size(), false) {
  // A function that failed to compile is null (the database then analyzes only functions whose
  // calls all compiled); what it calls, read from its statements, is still not a root.
  bool failed = false;
  for (const auto& f : program_.functions) {
    if (!f) {
      failed = true;
      continue;
    }
    for (const auto& in : f->code)
      if (in.op == vm::Op::CALL || in.op == vm::Op::CALLIF) called_[in.b] = true;
  }
  if (failed && decls_)
    for (const auto& callees : decls_->callGraph())
      for (uint32_t c : callees)
        if (c < called_.size()) called_[c] = true;
}

StateChecker::StateChecker(const vm::Program& program, const Declarations& decls, const std::vector<std::vector<uint32_t>>& callGraph)
    : program_(program), decls_(&decls), called_(program.functions.size(), false) {
  for (const auto& callees : callGraph)
    for (uint32_t c : callees)
      if (c < called_.size()) called_[c] = true;
}

std::vector<ValueSet> StateChecker::initialState() const {
  std::vector<ValueSet> v;
  for (const auto& a : program_.attributes) v.push_back(1ull << a.initial);
  return v;
}

std::string StateChecker::describe(uint16_t attribute, ValueSet set) const { return valueList(program_.attributes[attribute], set); }

Loc StateChecker::locOf(uint32_t function, uint32_t line, uint32_t col) const {
  Loc l;
  if (decls_ && function < decls_->functions().size()) l.file = decls_->functions()[function].decl->name.loc.file;
  l.line = line;
  l.col = col;
  l.len = 4;
  return l;
}

void StateChecker::join(State& into, const State& other) const {
  for (std::size_t i = 0; i < into.values.size(); ++i) {
    if (into.values[i] != other.values[i] && other.setBy[i].function != UINT32_MAX) into.setBy[i] = other.setBy[i];
    into.values[i] |= other.values[i];
  }
}

void StateChecker::applyCall(uint32_t callee, State& st, const Site& site, Diagnostics* diags, std::vector<CallFinding>* out) {
  const vm::Function& fn = *program_.functions[callee];
  const vm::Rule& rule = fn.rule;
  for (auto [attr, val] : rule.requires_) {
    ValueSet possible = st.values[attr];
    ValueSet want = 1ull << val;
    const vm::Attribute& a = program_.attributes[attr];
    // An unknown value might be the required one: that is a warning, not a proof of failure.
    Verdict verdict = possible == want ? Verdict::Holds : (possible & (want | kUnknownBit)) ? Verdict::MayFail : Verdict::Fails;
    if (verdict != Verdict::Holds) {
      if (out) out->push_back({site.step, callee, attr, val, possible, verdict, a.reasonability});
      if (verdict == Verdict::Fails && !a.reasonability && !firstFailure_) firstFailure_ = site.step;
      if (diags) {
        const vm::Function& caller = *program_.functions[site.caller];
        bool error = verdict == Verdict::Fails && !a.reasonability;
        std::string msg = "unsatisfied precondition at step " + std::to_string(site.step) + " (call " + fn.name + "): REQUIRES " +
                          a.name + "=" + a.values[val] + ", but " + a.name +
                          (verdict == Verdict::Fails ? " is " : " may be ") + valueList(a, possible & ~want) + " here";
        if (a.reasonability) msg += " (reasonability)";
        auto& d = diags->add(error ? Severity::Error : Severity::Warning,
                             locOf(site.caller, caller.lines[site.pc], caller.cols[site.pc]),
                             error ? "E-state" : a.reasonability ? "W-reasonability" : "W-state", msg);
        const Setter& s = st.setBy[attr];
        if (s.function != UINT32_MAX) {
          const vm::Function& setter = *program_.functions[s.function];
          d.notes.push_back({locOf(s.fileFn, s.line, s.col), a.name + " set by " + setter.name + " here"});
        } else if (decls_ && !(possible & kUnknownBit)) {
          if (const Symbol* sym = decls_->find(a.name)) d.notes.push_back({sym->loc, a.name + " has its initial value here"});
        }
      }
    }
    // Past this call the requirement held (the runtime refuses it otherwise).
    st.values[attr] = want;
  }
  const vm::Function& caller = *program_.functions[site.caller];
  for (auto [attr, val] : rule.changes) {
    st.values[attr] = 1ull << val;
    st.setBy[attr] = Setter{callee, caller.lines[site.pc], caller.cols[site.pc], site.caller};
  }
}

void StateChecker::analyze(uint32_t function, State& st, uint32_t& step, bool top, Diagnostics* diags,
                           std::vector<CallFinding>* out, int depth) {
  if (depth > kMaxInline) return;
  const vm::Function& fn = *program_.functions[function];
  for (uint32_t pc = 0; pc < fn.code.size(); ++pc) {
    const vm::Instr& in = fn.code[pc];
    // Nothing moves unless a checkstate guards it: a motion reached from a root without one.
    if (in.op == vm::Op::BUILTIN && diags && !guarded_ && in.b < program_.builtinFlags.size() &&
        (program_.builtinFlags[in.b] & vm::kMoves)) {
      diags->add(Severity::Warning, locOf(function, fn.lines[pc], fn.cols[pc]), "W-unguarded",
                 "'" + program_.builtinNames[in.b] + "' moves the robot outside any checkstate: the state machine cannot "
                 "refuse it; call it from a function with a checkstate");
      guarded_ = true;  // once per root: the first place says enough
    }
    if (in.op != vm::Op::CALL && in.op != vm::Op::CALLIF) continue;
    if (top) ++step;
    Site site{function, pc, step};
    const vm::Function& callee = *program_.functions[in.b];
    if (in.op == vm::Op::CALL) {
      if (callee.hasRule) applyCall(in.b, st, site, diags, out);
      else analyze(in.b, st, step, false, diags, out, depth + 1);
    } else {
      State taken = st;
      if (callee.hasRule) applyCall(in.b, taken, site, diags, out);
      else analyze(in.b, taken, step, false, diags, out, depth + 1);
      join(st, taken);
    }
  }
}

void StateChecker::checkAll(Diagnostics& diags) {
  for (uint32_t i = 0; i < program_.functions.size(); ++i) checkFunction(i, diags);
}

void StateChecker::checkFunction(uint32_t i, Diagnostics& diags) {
  if (!program_.functions[i]) return;
  const vm::Function& fn = *program_.functions[i];
  State st;
  st.setBy.assign(program_.attributes.size(), Setter{});
  if (fn.hasRule) {
    // An action's body runs where its REQUIRES hold; nothing is known of the rest.
    guarded_ = true;
    st.values.assign(program_.attributes.size(), kUnknownBit);
    for (auto [a, v] : fn.rule.requires_) st.values[a] = 1ull << v;
  } else if (fn.name.rfind("__", 0) == 0) {
    // The host's operator lines (named __*): they run from the live state, which the checker cannot
    // know; the runtime tests every REQUIRES against it before anything moves.
    guarded_ = false;
    st.values.assign(program_.attributes.size(), kUnknownBit);
  } else if (!called_[i]) {
    st.values = initialState();
    guarded_ = false;
  } else {
    return;  // a sub-script: checked inline where it is called
  }
  uint32_t step = 0;
  analyze(i, st, step, true, &diags, nullptr, 0);
}

uint32_t StateChecker::checkCalls(std::span<const uint32_t> functions, std::vector<CallFinding>* findings) {
  State st;
  st.values = initialState();
  st.setBy.assign(program_.attributes.size(), Setter{});
  firstFailure_ = 0;
  uint32_t step = 0;
  for (uint32_t f : functions) {
    ++step;
    const vm::Function& callee = *program_.functions[f];
    if (callee.hasRule) {
      // A call list has no call site of its own: the callee's checkstate stands for it.
      applyCall(f, st, Site{f, 0, step}, nullptr, findings);
    } else {
      analyze(f, st, step, false, nullptr, findings, 1);
    }
  }
  return firstFailure_;
}

Summary summarize(const vm::Program& program, uint32_t function) {
  Summary s;
  const vm::Function& fn = *program.functions[function];
  if (fn.hasRule) {
    s.declared = true;
    s.requires_ = fn.rule.requires_;
    for (auto [a, v] : fn.rule.changes) s.changes.push_back({a, 1ull << v});
    return s;
  }
  // Compose the callees in order: an entry requirement is one no earlier call established.
  std::vector<int> post(program.attributes.size(), -1);  // -1: untouched so far
  std::vector<ValueSet> postSet(program.attributes.size(), 0);
  std::vector<bool> maybe(program.attributes.size(), false);
  for (const auto& in : fn.code) {
    if (in.op != vm::Op::CALL && in.op != vm::Op::CALLIF) continue;
    Summary c = summarize(program, in.b);
    bool conditional = in.op == vm::Op::CALLIF;
    for (auto [a, v] : c.requires_)
      if (post[a] < 0 && !conditional && std::none_of(s.requires_.begin(), s.requires_.end(), [&, a = a](auto& p) { return p.first == a; }))
        s.requires_.push_back({a, v});
    for (auto [a, set] : c.changes) {
      if (conditional) {
        postSet[a] |= set;
        if (post[a] < 0) maybe[a] = true;
      } else {
        postSet[a] = set;
        maybe[a] = false;
      }
      post[a] = 1;
    }
    for (uint16_t a : c.maybeUnchanged) maybe[a] = true;
  }
  for (uint16_t a = 0; a < post.size(); ++a)
    if (post[a] >= 0) {
      s.changes.push_back({a, postSet[a]});
      if (maybe[a]) s.maybeUnchanged.push_back(a);
    }
  return s;
}

std::string formatSummary(const vm::Program& program, const Summary& s) {
  std::string out = "REQUIRES";
  if (s.requires_.empty()) out += " -";
  for (auto [a, v] : s.requires_) out += " " + program.attributes[a].name + "=" + program.attributes[a].values[v];
  out += "  CHANGES";
  if (s.changes.empty()) out += " -";
  for (auto [a, set] : s.changes) {
    out += " " + program.attributes[a].name + "=" + valueList(program.attributes[a], set);
    if (std::find(s.maybeUnchanged.begin(), s.maybeUnchanged.end(), a) != s.maybeUnchanged.end()) out += "(or unchanged)";
  }
  out += s.declared ? "  [declared]" : "  [computed]";
  return out;
}

std::unique_ptr<Analysis> checkStateMachine() { return std::make_unique<StateMachineAnalysis>(); }

void StateMachineAnalysis::prepare(const vm::Program& program, const Declarations& decls, const std::vector<std::vector<uint32_t>>& callGraph) {
  checker_ = std::make_unique<StateChecker>(program, decls, callGraph);
}

}  // namespace labseq::lang
