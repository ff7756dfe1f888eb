#pragma once
// The static state-machine checker: abstract interpretation over the set of values every
// attribute may have, through the calls of a sequence, sub-scripts (inlined) and callif (both
// outcomes). Runs over the compiled bytecode, so it sees exactly what the VM will run.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "lang/analysis.hpp"
#include "lang/declarations.hpp"
#include "lang/diagnostics.hpp"
#include "runtime/vm/bytecode.hpp"

namespace labseq::lang {

// One attribute's possible values: bit i = domain value i, kUnknownBit = cannot be known.
using ValueSet = uint64_t;
constexpr ValueSet kUnknownBit = 1ull << 63;

enum class Verdict : uint8_t { Holds, MayFail, Fails };

struct CallFinding {
  uint32_t step;       // 1-based index of the call in the checked sequence
  uint32_t function;   // the callee whose REQUIRES is at stake
  uint16_t attribute;
  uint16_t required;
  ValueSet possible;
  Verdict verdict;
  bool reasonability;
};

class StateChecker {
 public:
  StateChecker(const vm::Program& program, const Declarations* decls = nullptr);
  // The same, told who calls whom (Analysis::prepare's call graph) instead of reading every function.
  StateChecker(const vm::Program& program, const Declarations& decls, const std::vector<std::vector<uint32_t>>& callGraph);

  // Checks every root (a function without checkstate that no one calls) from the declared initial
  // state, and every function with checkstate from the state its REQUIRES guarantee.
  void checkAll(Diagnostics& diags);
  // The same for one function (nothing for a sub-script: it is checked where it is called).
  void checkFunction(uint32_t function, Diagnostics& diags);
  // Checks a list of calls from the initial state (what a sequence function does), without
  // diagnostics: the findings, and the step of the first call that fails on every path (0 if none).
  uint32_t checkCalls(std::span<const uint32_t> functions, std::vector<CallFinding>* findings = nullptr);

  std::vector<ValueSet> initialState() const;
  std::string describe(uint16_t attribute, ValueSet set) const;

 private:
  struct Setter {
    uint32_t function = UINT32_MAX;  // the function whose CHANGES set it; UINT32_MAX: initial value
    uint32_t line = 0, col = 0, fileFn = UINT32_MAX;  // the call site (in function fileFn)
  };
  struct State {
    std::vector<ValueSet> values;
    std::vector<Setter> setBy;
  };
  struct Site {
    uint32_t caller;  // function containing the call
    uint32_t pc;
    uint32_t step;
  };
  void analyze(uint32_t function, State& st, uint32_t& step, bool top, Diagnostics* diags, std::vector<CallFinding>* out, int depth);
  void applyCall(uint32_t callee, State& st, const Site& site, Diagnostics* diags, std::vector<CallFinding>* out);
  void join(State& into, const State& other) const;
  Loc locOf(uint32_t function, uint32_t line, uint32_t col) const;

  const vm::Program& program_;
  const Declarations* decls_;
  std::vector<bool> called_;  // by some function: not a root
  bool guarded_ = true;       // the function being checked runs under a checkstate
  uint32_t firstFailure_ = 0;
};

// The REQUIRES and CHANGES of a function as the lab sees it: declared by its checkstate, or
// computed from the calls it makes. Used by `labseq lint --summary` and the server's listing.
struct Summary {
  std::vector<std::pair<uint16_t, uint16_t>> requires_;       // on entry
  std::vector<std::pair<uint16_t, ValueSet>> changes;         // attribute -> possible values after
  std::vector<uint16_t> maybeUnchanged;                       // changed only on some paths
  bool declared = false;
};
Summary summarize(const vm::Program& program, uint32_t function);
std::string formatSummary(const vm::Program& program, const Summary& s);

// The state-machine checker as the script database's analysis.
class StateMachineAnalysis : public Analysis {
 public:
  void prepare(const vm::Program& program, const Declarations& decls, const std::vector<std::vector<uint32_t>>& callGraph) override;
  void analyze(uint32_t function, Diagnostics& diags) override { checker_->checkFunction(function, diags); }

 private:
  std::unique_ptr<StateChecker> checker_;
};
// For Database::setAnalysis.
std::unique_ptr<Analysis> checkStateMachine();

}  // namespace labseq::lang
