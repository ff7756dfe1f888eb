#include "runtime/journaled_gate.hpp"

namespace labseq {

Result<state::Schema> schemaOf(const vm::Program& program) {
  std::vector<state::AttributeSpec> specs;
  for (const auto& a : program.attributes) specs.push_back({a.name, a.values, a.values[a.initial], a.reasonability});
  return state::Schema::create(std::move(specs));
}

void JournaledGate::beginInvocation(const vm::Program* program, std::string arguments) {
  program_ = program;
  arguments_ = std::move(arguments);
  active_.clear();
  journalError_.clear();
  refused_ = false;
  guardedMotions_ = 0;
  failures_.clear();
  aborting = false;
}

bool JournaledGate::require(uint32_t function, const vm::Rule& rule, vm::ErrorText& why) {
  const std::string& name = program_->functions[function]->name;
  std::vector<state::Condition> required, changes;
  for (auto [a, v] : rule.requires_) required.push_back({a, v});
  for (auto [a, v] : rule.changes) changes.push_back({a, v});
  auto id = machine_.begin(name, active_.empty() ? std::string_view(arguments_) : std::string_view(), required, changes);
  if (!id) {
    why.set(id.error().message);
    if (id.error().code == ErrorCode::Refused) {
      refused_ = true;
      refusedFunction_ = function;
      if (auto r = machine_.check(required)) failures_ = r->failures;
    } else {
      journalError_ = id.error().message;
    }
    return false;
  }
  if (active_.empty()) outerStart_ = vm_.motions();
  active_.push_back({*id, vm_.motions()});
  return true;
}

void JournaledGate::complete(uint32_t, const vm::Rule&) {
  if (active_.empty()) return;
  auto r = machine_.complete(active_.back().id);
  active_.pop_back();
  if (active_.empty()) guardedMotions_ += vm_.motions() - outerStart_;
  if (!r) journalError_ = r.error().message;
}

void JournaledGate::interrupted(uint32_t, const vm::Rule& rule, std::string_view why) {
  if (active_.empty()) return;
  const Active a = active_.back();
  active_.pop_back();
  if (active_.empty()) guardedMotions_ += vm_.motions() - outerStart_;
  // When nothing moved since this checkstate, nothing it promised can have happened.
  unknown_.clear();
  if (vm_.motions() != a.motions)
    for (auto [attr, v] : rule.changes) unknown_.push_back(attr);
  auto r = aborting ? machine_.abort(a.id, why, unknown_) : machine_.fail(a.id, why, unknown_);
  if (!r) journalError_ = r.error().message;
}

vm::Durability JournaledGate::durable(vm::ErrorText& why) {
  switch (machine_.flushed()) {
    case state::StateMachine::Flush::Done: return vm::Durability::Durable;
    case state::StateMachine::Flush::Pending: return vm::Durability::Pending;
    case state::StateMachine::Flush::Failed: break;
  }
  if (journalError_.empty()) journalError_ = machine_.failure();
  why.set("the journal cannot be written: " + journalError_);
  return vm::Durability::Failed;
}

}  // namespace labseq
