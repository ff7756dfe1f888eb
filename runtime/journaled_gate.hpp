#pragma once
// The VM's StateGate over the live state machine and its journal, with the host's rules
// (docs/host.md): REQUIRES checked against the live state (reasonability attributes included) and
// journaled at checkstate; CHANGES committed when the function returns; when it does not, only
// what may have changed becomes unknown: nothing if nothing moved since its checkstate, else its
// CHANGES (the host then lets the robot's sensors re-establish what they can).
#include <cstdint>
#include <string>
#include <vector>

#include "runtime/state/state_machine.hpp"
#include "runtime/vm/vm.hpp"

namespace labseq {

// The journal's attribute schema from the script database's attribute declarations.
Result<state::Schema> schemaOf(const vm::Program& program);

class JournaledGate : public vm::StateGate {
 public:
  JournaledGate(state::StateMachine& machine, const vm::Vm& vm) : machine_(machine), vm_(vm) { active_.reserve(64); }

  bool require(uint32_t function, const vm::Rule& rule, vm::ErrorText& why) override;
  void complete(uint32_t function, const vm::Rule& rule) override;
  void interrupted(uint32_t function, const vm::Rule& rule, std::string_view why) override;
  // The journal is written behind (StateMachine::writeBehind): a motion waits until it holds
  // every state change before it.
  vm::Durability durable(vm::ErrorText& why) override;

  // Before each invocation: the program whose names the journal records, and the arguments.
  void beginInvocation(const vm::Program* program, std::string arguments);
  bool aborting = false;  // interrupted() records `aborted` rather than `failed`

  // A journal write that failed after the function had started: the invocation must stop.
  const std::string& journalError() const { return journalError_; }
  // The last refusal: which function, and every failing term with the live value.
  bool refused() const { return refused_; }
  uint32_t refusedFunction() const { return refusedFunction_; }
  const std::vector<state::Refusal::Failure>& refusal() const { return failures_; }
  // Motions of this invocation made while some checkstate was active (the state machine vouches
  // for them); the others were made outside it (an operator's raw line).
  uint64_t guardedMotions() const { return guardedMotions_; }

 private:
  struct Active {
    state::InvocationId id;
    uint64_t motions;  // the VM's count of motions at the checkstate
  };
  state::StateMachine& machine_;
  const vm::Vm& vm_;
  const vm::Program* program_ = nullptr;
  std::string arguments_;
  std::vector<Active> active_;  // one per frame whose checkstate passed
  std::vector<state::AttrIndex> unknown_;
  std::string journalError_;
  bool refused_ = false;
  uint64_t guardedMotions_ = 0, outerStart_ = 0;
  uint32_t refusedFunction_ = 0;
  std::vector<state::Refusal::Failure> failures_;
};

}  // namespace labseq
