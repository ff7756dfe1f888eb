#include "runtime/journaled_gate.hpp"

namespace labseq {

Result<state::Schema> schemaOf(const vm::Program& program) {
  std::vector<state::AttributeSpec> specs;
  for (const auto& a : program.attributes) specs.push_back({a.name, a.values, a.values[a.initial], a.reasonability});
  return state::Schema::create(std::move(specs));
}

std::vector<state::Condition> JournaledGate::conditions(const std::vector<std::pair<uint16_t, uint16_t>>& list) const {
  std::vector<state::Condition> out;
  for (auto [a, v] : list) out.push_back({a, v});
  return out;
}

bool JournaledGate::require(uint32_t function, const vm::Rule& rule, vm::ErrorText& why) {
  const std::string& name = program_->functions[function]->name;
  auto id = machine_.begin(name, arguments_, conditions(rule.requires_), conditions(rule.changes));
  if (!id) {
    why.set(id.error().message);
    return false;
  }
  active_.push_back(*id);
  return true;
}

void JournaledGate::complete(uint32_t, const vm::Rule&) {
  if (active_.empty()) return;
  auto r = machine_.complete(active_.back());
  active_.pop_back();
  if (!r) journalError_ = r.error().message;
}

void JournaledGate::interrupted(uint32_t, const vm::Rule&, std::string_view why) {
  if (active_.empty()) return;
  auto r = aborting ? machine_.abort(active_.back(), why) : machine_.fail(active_.back(), why);
  active_.pop_back();
  if (!r) journalError_ = r.error().message;
}

}  // namespace labseq
