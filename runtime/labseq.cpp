#include "runtime/labseq.hpp"

#include "lang/statecheck.hpp"
#include "runtime/arguments.hpp"

namespace labseq {

namespace {

bool sameAttributes(const vm::Program& program, const state::Schema& schema) {
  if (program.attributes.size() != schema.size()) return false;
  for (std::size_t i = 0; i < program.attributes.size(); ++i) {
    const auto& a = program.attributes[i];
    const auto& b = schema.attribute(static_cast<state::AttrIndex>(i));
    if (a.name != b.name || a.values != b.domain || a.initial != b.initial || a.reasonability != b.reasonability) return false;
  }
  return true;
}

}  // namespace

Runtime::Runtime(RuntimeOptions options, const vm::BuiltinTable& builtins, vm::Host& host)
    : options_(std::move(options)), db_(options_.roots, builtins, options_.changes), vm_(builtins, host, nullptr, options_.limits) {
  db_.setAnalysis(lang::checkStateMachine);
}

std::unique_ptr<Runtime> Runtime::open(RuntimeOptions options, const vm::BuiltinTable& builtins, vm::Host& host, std::string& error) {
  std::unique_ptr<Runtime> rt(new Runtime(std::move(options), builtins, host));
  rt->db_.refresh();
  auto program = rt->db_.lastGood();
  if (!program) {
    error = "the script database has errors; run labseq lint";
    return nullptr;
  }
  auto schema = schemaOf(*program);
  if (!schema) {
    error = schema.error().message;
    return nullptr;
  }
  auto machine = rt->options_.createJournal ? state::StateMachine::create(rt->options_.journal, *schema)
                                            : state::StateMachine::open(rt->options_.journal, *schema);
  if (!machine) {
    error = machine.error().message;
    return nullptr;
  }
  rt->machine_ = std::make_unique<state::StateMachine>(std::move(*machine));
  rt->gate_ = std::make_unique<JournaledGate>(*rt->machine_);
  rt->vm_.setGate(rt->gate_.get());
  return rt;
}

bool Runtime::start(std::string_view function, const std::vector<std::string>& args) {
  error_.clear();
  if (vm_.state() == vm::RunState::Suspended || vm_.state() == vm::RunState::Ready) {
    error_ = "busy: another function is running";
    return false;
  }
  // What changed on disk is re-read and re-checked before anything moves.
  db_.refresh();
  auto program = db_.program();
  if (!program && options_.keepLastGood) program = db_.lastGood();
  if (!program) {
    error_ = "refused: the script database does not pass the check (" + std::to_string(db_.diagnostics().errorCount()) + " errors)";
    return false;
  }
  if (program != loaded_) {
    // The journal records the attributes it was opened with: scripts whose attributes changed since
    // would have the live state read against the wrong domains.
    if (!sameAttributes(*program, machine_->schema())) {
      error_ = "refused: the scripts' attributes changed since the state journal was opened; restart the runtime (an operator migrates the journal)";
      return false;
    }
    vm::ErrorText why;
    if (!vm_.load(program, why)) {
      error_ = std::string(why.view());
      return false;
    }
    loaded_ = program;
  }
  int index = program->findFunction(function);
  if (index < 0) {
    error_ = "no function '" + std::string(function) + "'";
    return false;
  }
  std::vector<vm::Value> values;
  if (!parseArguments(*program, *program->functions[static_cast<std::size_t>(index)], args, values, error_)) return false;
  std::string joined;
  for (auto& a : args) joined += (joined.empty() ? "" : " ") + a;
  gate_->setProgram(program.get(), joined);
  gate_->aborting = false;
  return vm_.invoke(static_cast<uint32_t>(index), values);
}

vm::RunState Runtime::run() { return checkJournal(vm_.run()); }
vm::RunState Runtime::resume() { return checkJournal(vm_.resume()); }

vm::RunState Runtime::checkJournal(vm::RunState state) {
  // A state change that could not be journaled must not be acted on: stop the invocation.
  if (!gate_->journalError().empty() && (state == vm::RunState::Suspended || state == vm::RunState::Ready)) {
    error_ = "journal write failed: " + gate_->journalError();
    abort(error_);
    return vm_.state();
  }
  return state;
}

void Runtime::abort(std::string_view reason) {
  gate_->aborting = true;
  vm_.abort(reason);
}

}  // namespace labseq
