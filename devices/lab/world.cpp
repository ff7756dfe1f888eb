#include "devices/lab/world.hpp"

#include <sstream>

#include "builtins/standard.hpp"

namespace labseq::lab {

// ------------------------------------------------------------------------------------------ gate

void MemoryGate::reset(const vm::Program& program) {
  program_ = &program;
  values_.assign(program.attributes.size(), 0);
  for (std::size_t i = 0; i < program.attributes.size(); ++i) values_[i] = program.attributes[i].initial;
}

bool MemoryGate::require(uint32_t function, const vm::Rule& rule, vm::ErrorText& why) {
  std::string msg;
  for (const auto& [a, v] : rule.requires_) {
    const auto& attr = program_->attributes[a];
    if (values_[a] == v) continue;
    if (attr.reasonability) continue;  // advisory only (the checker warned)
    if (!msg.empty()) msg += "; ";
    msg += "requires " + attr.name + "=" + attr.values[v] + ", but " + attr.name + " is " +
           (values_[a] < 0 ? std::string("unknown") : attr.values[static_cast<std::size_t>(values_[a])]);
  }
  if (msg.empty()) return true;
  why.format("%s refused: %s", program_->functions[function]->name.c_str(), msg.c_str());
  return false;
}

void MemoryGate::complete(uint32_t, const vm::Rule& rule) {
  for (const auto& [a, v] : rule.changes) values_[a] = v;
}

void MemoryGate::interrupted(uint32_t, const vm::Rule& rule, std::string_view) {
  for (const auto& [a, v] : rule.changes) values_[a] = -1;
}

std::string MemoryGate::describe() const {
  std::string s;
  for (std::size_t i = 0; i < values_.size(); ++i) {
    if (!s.empty()) s += " ";
    const auto& attr = program_->attributes[i];
    s += attr.name + "=" + (values_[i] < 0 ? std::string("UNKNOWN") : attr.values[static_cast<std::size_t>(values_[i])]);
  }
  return s;
}

// ------------------------------------------------------------------------------------------ world

World::World(LabOptions options, std::vector<std::string> roots) : options_(std::move(options)) {
  robot_ = std::make_unique<SimRobot>(options_);
  builtins::registerStandard(table_, robot_.get());
  db_ = std::make_unique<Database>(std::move(roots), table_);
}

World::~World() = default;

bool World::load(std::string& why) {
  if (!db_->refresh() || !db_->program()) {
    std::ostringstream o;
    lang::printDiagnostics(o, db_->sources(), db_->diagnostics(), lang::DiagnosticFormat::Text, false);
    why = "the scripts do not check:\n" + o.str();
    return false;
  }
  program_ = db_->program();
  if (!robot_->setup(*program_, why)) return false;
  gate_.reset(*program_);
  vm_ = std::make_unique<vm::Vm>(table_, *robot_, &gate_);
  vm::ErrorText err;
  if (!vm_->load(program_, err)) {
    why = std::string(err.view());
    return false;
  }
  vm_->setObserver(&World::observe, this);
  return true;
}

void World::observe(void* self, const vm::Event& e) {
  World& w = *static_cast<World*>(self);
  RunResult* r = w.current_;
  if (!r) return;
  const vm::Program& p = *w.program_;
  const double now = w.robot_->time();
  const auto& fn = *p.functions[e.function];
  switch (e.kind) {
    case vm::EventKind::BuiltinStart: {
      TimelineEntry t;
      t.function = fn.name;
      t.file = fn.file;
      t.line = e.line;
      t.command = e.builtin < p.builtinNames.size() ? p.builtinNames[e.builtin] : w.table_.at(e.builtin).signature.name;
      t.depth = e.depth;
      t.start = t.end = now;
      r->timeline.push_back(std::move(t));
      w.open_.push_back(r->timeline.size() - 1);
      break;
    }
    case vm::EventKind::BuiltinEnd:
      if (!w.open_.empty()) {
        r->timeline[w.open_.back()].end = now;
        w.open_.pop_back();
      }
      break;
    case vm::EventKind::CallEnter:
      if (e.depth == 2) {
        r->actions.push_back({fn.name, now, now, false});
        w.openActions_.push_back(r->actions.size() - 1);
      }
      break;
    case vm::EventKind::CallReturn:
      if (e.depth == 2 && !w.openActions_.empty()) {
        r->actions[w.openActions_.back()].end = now;
        r->actions[w.openActions_.back()].ok = true;
        w.openActions_.pop_back();
      }
      break;
    case vm::EventKind::Failed:
    case vm::EventKind::Aborted:
      r->where.clear();
      for (uint32_t i = 0; i + 1 < w.vm_->depth(); ++i) {  // the call chain, outermost first
        const vm::Frame& f = w.vm_->frame(i);
        const uint32_t pc = f.pc ? f.pc - 1 : 0;
        r->where += f.fn->name + ":" + std::to_string(pc < f.fn->lines.size() ? f.fn->lines[pc] : f.fn->line) + " > ";
      }
      r->where += fn.name + " (" + fn.file + ":" + std::to_string(e.line) + ")";
      for (std::size_t i : w.open_) {
        r->timeline[i].end = now;
        r->timeline[i].failed = true;
      }
      w.open_.clear();
      for (std::size_t i : w.openActions_) r->actions[i].end = now;
      w.openActions_.clear();
      break;
    default: break;
  }
}

RunResult World::run(const std::string& function, const std::function<void(const RunResult&, double)>& progress) {
  RunResult r;
  const auto wall0 = std::chrono::steady_clock::now();
  const double sim0 = robot_->time();
  int f = program_ ? program_->findFunction(function) : -1;
  if (f < 0) {
    r.error = "no function '" + function + "' in the scripts";
    return r;
  }
  if (!program_->functions[f]->params.empty()) {
    r.error = "function '" + function + "' takes parameters; a dry run invokes functions without arguments";
    return r;
  }
  current_ = &r;
  open_.clear();
  openActions_.clear();
  if (!vm_->invoke(static_cast<uint32_t>(f), {})) {
    r.error = "cannot invoke '" + function + "'";
    current_ = nullptr;
    return r;
  }
  vm::RunState st = vm_->run();
  while (st == vm::RunState::Suspended) {
    st = vm_->resume();
    if (progress) progress(r, robot_->time());
  }
  if (st != vm::RunState::Finished) {
    r.error = std::string(vm_->error());
    robot_->halt();  // safe stop: whatever moved comes to rest, brakes on
  }
  robot_->settle();
  r.ok = st == vm::RunState::Finished;
  r.simSeconds = robot_->time() - sim0;
  r.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  current_ = nullptr;
  return r;
}

}  // namespace labseq::lab
