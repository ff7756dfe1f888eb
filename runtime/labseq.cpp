#include "runtime/labseq.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <chrono>
#include <cstring>
#include <sstream>

#include <nlohmann/json.hpp>

#include "builtins/standard.hpp"
#include "lang/diagnostics.hpp"
#include "lang/statecheck.hpp"
#include "runtime/arguments.hpp"
#include "runtime/closest_name.hpp"

namespace labseq {

namespace {

using json = nlohmann::json;

constexpr const char* kLinesFunction = "__repl";  // the statecheck leaves functions named __* alone
constexpr const char* kExecutionKey = "host.execution";
constexpr const char* kMeasuredKey = "host.measured";
constexpr const char* kMessageKey = "host.message";
constexpr const char* kEstopKey = "host.estop";
constexpr const char* kNoticeKey = "host.notice";

// A journal record's text. What it quotes (a caller's name, a file name, a device's or the OS's
// words) need not be UTF-8: such bytes become U+FFFD rather than an exception mid-invocation.
std::string journalText(const json& record) { return record.dump(-1, ' ', false, json::error_handler_t::replace); }

bool sameAttributes(const vm::Program& program, const state::Schema& schema) {
  if (program.attributes.size() != schema.size()) return false;
  for (std::size_t i = 0; i < program.attributes.size(); ++i) {
    const auto& a = program.attributes[i];
    const auto& b = schema.attribute(static_cast<state::AttrIndex>(i));
    if (a.name != b.name || a.values != b.domain || a.initial != b.initial || a.reasonability != b.reasonability) return false;
  }
  return true;
}

std::vector<std::string> withScratch(std::vector<std::string> roots, const std::filesystem::path& scratch) {
  if (!scratch.empty()) roots.push_back(scratch.string());
  return roots;
}

// A file in a folder the host owns, opened without following a symlink (a planted link must not
// make the host write elsewhere).
Result<> writeOwnedFile(const std::filesystem::path& path, const std::string& text) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK, 0600);
  if (fd < 0) return Error{ErrorCode::Io, "cannot write " + path.string() + ": " + std::strerror(errno)};
  struct stat st{};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Error{ErrorCode::Io, path.string() + " is not a regular file"};
  }
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      return Error{ErrorCode::Io, "cannot write " + path.string() + ": " + std::strerror(errno)};
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  ::close(fd);
  return {};
}

Result<> ownFolder(const std::filesystem::path& dir) {
  if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST) return Error{ErrorCode::Io, "cannot create " + dir.string() + ": " + std::strerror(errno)};
  struct stat st{};
  if (::lstat(dir.c_str(), &st) != 0) return Error{ErrorCode::Io, dir.string() + ": " + std::strerror(errno)};
  if (!S_ISDIR(st.st_mode)) return Error{ErrorCode::Invalid, dir.string() + " is not a folder (a symlink is refused)"};
  if (st.st_uid != ::geteuid()) return Error{ErrorCode::Invalid, dir.string() + " belongs to another user"};
  return {};
}

void registerCommands(vm::BuiltinTable& table, builtins::Robot& robot, const std::function<void(vm::BuiltinTable&)>& more) {
  builtins::registerStandard(table, &robot);
  if (more) more(table);
}

const char* runStateOutcome(vm::RunState s) {
  switch (s) {
    case vm::RunState::Finished: return "finished";
    case vm::RunState::Aborted: return "aborted";
    default: return "failed";
  }
}

json poseJson(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return {t.translation().x(), t.translation().y(), t.translation().z(), q.w(), q.x(), q.y(), q.z()};
}

bool poseOf(const json& j, Eigen::Isometry3d& out) {
  if (!j.is_array() || j.size() != 7) return false;
  for (const auto& v : j)
    if (!v.is_number()) return false;
  Eigen::Quaterniond q(j[3].get<double>(), j[4].get<double>(), j[5].get<double>(), j[6].get<double>());
  if (q.norm() < 0.5) return false;
  out = Eigen::Isometry3d::Identity();
  out.linear() = q.normalized().toRotationMatrix();
  out.translation() = Eigen::Vector3d(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  return true;
}

}  // namespace

const char* failureName(Failure f) {
  switch (f) {
    case Failure::None: return "none";
    case Failure::StateRefused: return "state refused";
    case Failure::DeviceFault: return "device fault";
    case Failure::ScriptFailed: return "script failed";
    case Failure::Aborted: return "aborted";
    case Failure::Journal: return "journal";
  }
  return "?";
}

const char* refusedName(Refused r) {
  switch (r) {
    case Refused::Busy: return "busy";
    case Refused::NoSuchFunction: return "no such function";
    case Refused::BadArguments: return "bad arguments";
    case Refused::CheckFailed: return "check failed";
    case Refused::SchemaChanged: return "attributes changed";
    case Refused::OperatorOnly: return "operator only";
    case Refused::NoLines: return "no lines";
    case Refused::Journal: return "journal";
  }
  return "?";
}

Runtime::Runtime(Options options, builtins::Robot& robot, vm::Host& frames)
    : options_(std::move(options)),
      robot_(robot, &Runtime::onDrive, &Runtime::where, this),
      builtins_(),
      db_((registerCommands(builtins_, robot_, options_.moreCommands), withScratch(options_.roots, options_.scratchDir)), builtins_, options_.changes),
      vm_(builtins_, frames, nullptr, options_.limits) {
  db_.setAnalysis(lang::checkStateMachine);
}

Runtime::~Runtime() = default;

std::unique_ptr<Runtime> Runtime::open(Options options, builtins::Robot& robot, vm::Host& frames, std::string& why) {
  // Refused before anything is created beside it (the state machine says the same at its open).
  std::error_code ec;
  if (!options.createJournal && !std::filesystem::exists(std::filesystem::symlink_status(options.journal, ec))) {
    why = "no journal at " + options.journal.string() + ": create one with labseq state init";
    return nullptr;
  }
  if (!options.scratchDir.empty()) {
    if (auto r = ownFolder(options.scratchDir); !r) {
      why = r.error().message;
      return nullptr;
    }
    if (auto r = writeOwnedFile(options.scratchDir / "repl.seq", "# labseq: an operator's lines are written here while they run\n"); !r) {
      why = r.error().message;
      return nullptr;
    }
  }
  std::unique_ptr<Runtime> rt(new Runtime(std::move(options), robot, frames));
  rt->db_.refresh();
  auto program = rt->db_.lastGood();
  if (!program) {
    std::ostringstream o;
    lang::printDiagnostics(o, rt->db_.sources(), rt->db_.diagnostics(), lang::DiagnosticFormat::Text, false);
    why = "the scripts do not check:\n" + o.str();
    return nullptr;
  }
  if (!rt->robot_.bind(*program, why)) return nullptr;
  auto schema = schemaOf(*program);
  if (!schema) {
    why = schema.error().message;
    return nullptr;
  }
  auto machine = rt->options_.createJournal ? state::StateMachine::create(rt->options_.journal, *schema)
                                            : state::StateMachine::open(rt->options_.journal, *schema);
  if (!machine) {
    why = machine.error().message;
    return nullptr;
  }
  rt->machine_ = std::make_unique<state::StateMachine>(std::move(*machine));
  rt->gate_ = std::make_unique<JournaledGate>(*rt->machine_, rt->vm_);
  rt->vm_.setGate(rt->gate_.get());
  rt->vm_.setObserver(&Runtime::observe, rt.get());
  vm::ErrorText err;
  if (!rt->vm_.load(program, err)) {
    why = std::string(err.view());
    return nullptr;
  }
  rt->loaded_ = program;
  rt->computeArmAttributes();
  rt->restoreMeasured();
  // Where the robot starts from, as it knows the lab.
  if (std::string inventory = rt->robot_.inventoryJson(); !inventory.empty()) {
    (void)rt->machine_->recordSample(kInventoryKey, inventory);
    rt->journaledInventory_ = rt->robot_.inventoryRevision();
  }
  // From here the realtime loop never waits for the disk: commits are written on the journal's
  // thread, a motion waits until the state before it is durable, an end is reported once it is.
  rt->machine_->writeBehind();
  return rt;
}

// ---- what the checker vouches for, what the arm may change ---------------------------------

void Runtime::computeArmAttributes() {
  const vm::Program& p = *loaded_;
  const std::size_t n = p.functions.size();
  // 0 = not yet known, 1 = no, 2 = yes; the call graph has no cycles (the checker proves it).
  std::vector<uint8_t> arm(n, 0);
  vouched_.assign(n, 0);
  auto isArm = [&](auto&& self, uint32_t f) -> bool {
    if (arm[f]) return arm[f] == 2;
    arm[f] = 1;
    bool yes = false;
    for (const auto& in : p.functions[f]->code) {
      if (in.op == vm::Op::BUILTIN) {
        const uint8_t flags = p.builtinFlags[in.b];
        yes |= (flags & vm::kMoves) && !(flags & vm::kDrives);
      } else if (in.op == vm::Op::CALL || in.op == vm::Op::CALLIF) {
        yes |= self(self, in.b);
      }
    }
    arm[f] = yes ? 2 : 1;
    return yes;
  };
  std::vector<uint8_t> seen(p.attributes.size(), 0);
  armAttributes_.clear();
  for (uint32_t f = 0; f < n; ++f) {
    if (!p.functions[f] || !isArm(isArm, f)) continue;
    for (auto [a, v] : p.functions[f]->rule.changes)
      if (!seen[a]) {
        seen[a] = 1;
        armAttributes_.push_back(a);
      }
  }
  // A function is vouched for when it has a checkstate, or is a sequence: calls (no commands, no
  // transform assignments) of vouched functions.
  auto vouch = [&](auto&& self, uint32_t f) -> bool {
    if (vouched_[f]) return vouched_[f] == 2;
    vouched_[f] = 1;
    const vm::Function& fn = *p.functions[f];
    bool yes = fn.hasRule;
    if (!yes) {
      yes = true;
      bool anyCall = false;
      for (const auto& in : fn.code) {
        if (in.op == vm::Op::CALL) {
          anyCall = true;
          yes &= self(self, in.b);
        } else if (in.op != vm::Op::RET) {
          yes = false;
        }
      }
      yes &= anyCall;
    }
    vouched_[f] = yes ? 2 : 1;
    return yes;
  };
  for (uint32_t f = 0; f < n; ++f)
    if (p.functions[f]) vouch(vouch, f);
}

bool Runtime::vouched(uint32_t function) const { return function < vouched_.size() && vouched_[function] == 2; }

// ---- starting ------------------------------------------------------------------------------

std::optional<Refusal> Runtime::load(bool forLines) {
  db_.refresh();
  auto program = db_.program();
  // An operator's lines that fail the check are never run from the last good program: that one
  // holds the lines typed before.
  if (!program && options_.keepLastGood && !forLines) program = db_.lastGood();
  if (!program)
    return Refusal{Refused::CheckFailed, "refused: the script database does not pass the check (" + std::to_string(db_.diagnostics().errorCount()) + (db_.diagnostics().errorCount() == 1 ? " error" : " errors") + ")"};
  if (program == loaded_) return std::nullopt;
  // The journal records the attributes it was opened with: scripts whose attributes changed since
  // would have the live state read against the wrong domains.
  if (!sameAttributes(*program, machine_->schema()))
    return Refusal{Refused::SchemaChanged,
                   "refused: the scripts' attributes changed since the state journal was opened; restart the runtime (an operator migrates the journal)"};
  auto keep = measured();
  vm::ErrorText why;
  if (!vm_.load(program, why)) return Refusal{Refused::CheckFailed, std::string(why.view())};
  loaded_ = program;
  for (const auto& [name, pose] : keep)
    for (std::size_t i = 0; i < program->globalTrsfNames.size(); ++i)
      if (program->globalTrsfNames[i] == name) vm_.setGlobal(static_cast<uint32_t>(i), pose);
  computeArmAttributes();
  return std::nullopt;
}

Result<> Runtime::writeLines(const RunRequest& request) {
  std::string text = std::string("function ") + kLinesFunction + "\n";
  if (request.speed != 1) text += "pushspeed " + std::to_string(request.speed) + "\n";
  text += request.lines + "\n";
  if (request.speed != 1) text += "popspeed\n";
  text += "end\n";
  return writeOwnedFile(options_.scratchDir / "repl.seq", text);
}

// An operator's lines that do not compile make the database fail the check, but the scripts are
// fine: the refusal says it is the lines (their diagnostics follow it).
bool Runtime::onlyLinesFail() const {
  const auto lines = (options_.scratchDir / "repl.seq").lexically_normal();
  std::size_t inLines = 0;
  for (const auto& d : db_.diagnostics().all())
    if (d.severity == lang::Severity::Error) inLines += std::filesystem::path(db_.sources().path(d.loc.file)).lexically_normal() == lines;
  return inLines > 0 && inLines == db_.diagnostics().errorCount();
}

void Runtime::clearLines() {
  if (!options_.scratchDir.empty()) (void)writeOwnedFile(options_.scratchDir / "repl.seq", "# labseq: an operator's lines are written here while they run\n");
}

std::optional<Refusal> Runtime::start(const RunRequest& request) {
  if (running()) return Refusal{Refused::Busy, "'" + request_.function + "' (execution " + std::to_string(execution_) + ") is running; one function at a time"};
  const bool lines = request.function.empty();
  std::string function = request.function;
  if (lines) {
    if (request.caller != Caller::Operator) return Refusal{Refused::OperatorOnly, "script lines are operator actions: the process-control interface invokes functions"};
    if (options_.scratchDir.empty()) return Refusal{Refused::NoLines, "this runtime does not run script lines (no scratch folder)"};
    if (auto w = writeLines(request); !w) return Refusal{Refused::Journal, w.error().message};
    function = kLinesFunction;
  }
  auto refused = load(lines);
  if (refused) {
    if (lines && refused->reason == Refused::CheckFailed && onlyLinesFail()) refused->message = "refused: these lines do not pass the check";
    if (lines) clearLines();
    return refused;
  }
  const vm::Program& p = *loaded_;
  const int index = p.findFunction(function);
  if (index < 0) {
    std::vector<std::string> names;
    for (const auto& f : p.functions)
      if (f && f->name.rfind("__", 0) != 0) names.push_back(f->name);
    const std::string best = closestName(function, names);
    return Refusal{Refused::NoSuchFunction, "no function '" + function + "'" + (best.empty() ? std::string() : " (did you mean '" + best + "'?)")};
  }
  const vm::Function& fn = *p.functions[static_cast<std::size_t>(index)];
  if (!lines && request.caller == Caller::ProcessControl && !vouched(static_cast<uint32_t>(index)))
    return Refusal{Refused::OperatorOnly, "'" + function + "' has no checkstate and is not a sequence of functions that have one: the state machine cannot vouch for it, so it is an operator action (the REPL, or a server client that invokes it as the operator)"};
  std::vector<vm::Value> values;
  std::string why;
  if (!parseArguments(p, fn, request.args, values, why)) {
    if (lines) clearLines();
    return Refusal{Refused::BadArguments, why};
  }
  std::string joined;
  for (const auto& a : request.args) joined += (joined.empty() ? "" : " ") + a;
  json rec = {{"event", "start"}, {"function", lines ? std::string(kLinesFunction) : function}, {"args", request.args},
              {"who", request.who}, {"caller", request.caller == Caller::Operator ? "operator" : "process control"}};
  if (lines) rec["lines"] = request.lines;
  auto seq = machine_->recordSample(kExecutionKey, journalText(rec));
  if (!seq) {
    if (lines) clearLines();
    return Refusal{Refused::Journal, "the journal cannot be written: " + seq.error().message};
  }
  request_ = request;
  request_.function = function;
  execution_ = *seq;
  outcome_ = Outcome{};
  failFunction_.clear();
  failFile_.clear();
  failWhere_.clear();
  failLine_ = 0;
  lastBuiltin_ = UINT16_MAX;
  builtinOpen_ = justEnded_ = failedInCommand_ = false;
  drove_ = false;
  robot_.beginInvocation();
  motionsAtStart_ = vm_.motions();
  suspendedOnLast_ = false;
  valuesAtStart_.assign(machine_->values().begin(), machine_->values().end());
  startedAt_ = std::chrono::steady_clock::now();
  gate_->beginInvocation(loaded_.get(), joined);
  if (!vm_.invoke(static_cast<uint32_t>(index), values)) return Refusal{Refused::BadArguments, "cannot invoke '" + function + "'"};
  return std::nullopt;
}

// ---- running -------------------------------------------------------------------------------

vm::RunState Runtime::run() { return settling_ ? settle() : after(vm_.run()); }
vm::RunState Runtime::resume() { return settling_ ? settle() : after(vm_.resume()); }

vm::RunState Runtime::settle() {
  switch (machine_->flushed()) {
    case state::StateMachine::Flush::Pending: return vm::RunState::Suspended;
    case state::StateMachine::Flush::Done: break;
    case state::StateMachine::Flush::Failed:
      // The end (or a change before it) is not in the journal: the invocation did not end as
      // recorded. The state machine's values are what a restart would recover from the journal.
      if (outcome_.failure != Failure::Journal) {
        outcome_.failure = Failure::Journal;
        outcome_.message = "the journal cannot be written: " + machine_->failure();
        if (ended_ == vm::RunState::Finished) ended_ = outcome_.state = vm::RunState::Failed;
      }
      break;
  }
  settling_ = false;
  return ended_;
}

vm::RunState Runtime::after(vm::RunState st) {
  journalNotices();
  journalInventory();
  if (st == vm::RunState::Suspended) suspendedOnLast_ = true;  // the running command got under way
  if (st == vm::RunState::Suspended || st == vm::RunState::Ready) {
    // A state change that could not be journaled must not be acted on: stop the invocation.
    if (!gate_->journalError().empty()) {
      gate_->aborting = true;
      vm_.abort("the journal cannot be written: " + gate_->journalError());
      finish(vm_.state());
      return settle();
    }
    return vm_.state();
  }
  if (st == vm::RunState::Idle) return st;
  finish(st);
  return settle();
}

void Runtime::abort(std::string_view reason, std::string_view who) {
  if (!vmRunning()) return;
  gate_->aborting = true;
  request_.who = std::string(who);
  vm_.abort(reason);
  finish(vm_.state());
}

void Runtime::emergencyStop(std::string_view reason, std::string_view who) {
  robot_.halt();  // first: nothing is journaled before the robot stands
  json rec = {{"reason", reason}, {"who", who}, {"execution", running() ? json(execution_) : json(nullptr)}};
  (void)machine_->recordSample(kEstopKey, journalText(rec));
  if (running()) abort(reason, who);
}

void Runtime::observe(void* self, const vm::Event& e) {
  auto& rt = *static_cast<Runtime*>(self);
  switch (e.kind) {
    case vm::EventKind::BuiltinStart:
      rt.lastBuiltin_ = e.builtin;
      rt.builtinOpen_ = true;
      rt.suspendedOnLast_ = false;
      break;
    case vm::EventKind::BuiltinEnd:
      rt.builtinOpen_ = false;
      rt.justEnded_ = true;  // a failure right after it is the command's (the VM unwinds first)
      return rt.forward(e);
    case vm::EventKind::Failed:
    case vm::EventKind::Aborted: {
      rt.failedInCommand_ = rt.builtinOpen_ || rt.justEnded_;
      const vm::Program& p = *rt.loaded_;
      const auto& fn = *p.functions[e.function];
      rt.failFunction_ = fn.name;
      rt.failFile_ = fn.file;
      rt.failLine_ = e.line;
      rt.failWhere_.clear();
      for (uint32_t i = 0; i + 1 < rt.vm_.depth(); ++i) {  // the call chain, outermost first
        const vm::Frame& f = rt.vm_.frame(i);
        const uint32_t pc = f.pc ? f.pc - 1 : 0;
        rt.failWhere_ += f.fn->name + ":" + std::to_string(pc < f.fn->lines.size() ? f.fn->lines[pc] : f.fn->line) + " > ";
      }
      rt.failWhere_ += fn.name + " (" + fn.file + ":" + std::to_string(e.line) + ")";
      break;
    }
    default: break;
  }
  rt.justEnded_ = false;
  rt.forward(e);
}

void Runtime::onDrive(void* self) {
  auto& rt = *static_cast<Runtime*>(self);
  rt.vm_.resetGlobals();
  rt.drove_ = true;
}

// ---- ending --------------------------------------------------------------------------------

namespace {

std::string deviceOf(const vm::Signature& s) {
  const std::string word = s.name.substr(0, s.name.find(' '));
  if (s.flags & vm::kDrives) return "platform";
  if (word == "open" || word == "close") return "gripper";
  if (word == "centerregion" || word == "centermodel" || word == "confirmmodel" || word == "selectslot") return "camera";
  if (word == "readbarcode") return "scanner";
  if (word == "wait" || word == "message" || word == "fail" || word == "pushspeed" || word == "popspeed") return "script";
  return "arm";
}

}  // namespace

void Runtime::finish(vm::RunState st) {
  const vm::Program& p = *loaded_;
  const auto& schema = machine_->schema();
  const std::vector<state::Value>& before = valuesAtStart_;
  robot_.unwindSpeed();
  if (st != vm::RunState::Finished) robot_.halt();  // whatever moved comes to rest, brakes on
  Outcome o;
  o.state = st;
  o.moved = vm_.motions() != motionsAtStart_;
  if (st != vm::RunState::Finished) {
    o.message = std::string(vm_.error());
    o.function = failFunction_;
    o.file = failFile_;
    o.line = failLine_;
    o.where = failWhere_;
    if (!gate_->journalError().empty()) {
      o.failure = Failure::Journal;
    } else if (st == vm::RunState::Aborted) {
      o.failure = Failure::Aborted;
    } else if (gate_->refused()) {
      o.failure = Failure::StateRefused;
      o.function = p.functions[gate_->refusedFunction()]->name;
      for (const auto& f : gate_->refusal())
        o.refusal.push_back({schema.attribute(f.attr).name, f.current == state::kUnknown ? "unknown" : std::string(schema.valueName(f.attr, f.current)),
                             std::string(schema.valueName(f.attr, f.required))});
    } else if (failedInCommand_ && lastBuiltin_ < builtins_.size()) {
      const vm::Signature& sig = builtins_.at(lastBuiltin_).signature;
      o.command = sig.name;
      o.device = deviceOf(sig);
      o.failure = o.device == "script" ? Failure::ScriptFailed : Failure::DeviceFault;
    } else {
      o.failure = Failure::ScriptFailed;
    }
    // The failing action itself: an arm or gripper motion that got under way may have changed what
    // the robot holds whichever function's CHANGES name it (a tube slips out during a move: the
    // gripper changed too). Those are the attributes a sensor can re-establish.
    const bool armCommand = failedInCommand_ && lastBuiltin_ < builtins_.size() && (p.builtinFlags[lastBuiltin_] & vm::kMoves) &&
                            !(p.builtinFlags[lastBuiltin_] & vm::kDrives);
    if (armCommand && suspendedOnLast_ && o.failure != Failure::StateRefused)
      markUnknown(sensedAttributes(), o.function + " failed during " + (o.command.empty() ? std::string("an arm motion") : o.command) + ": " + o.message);
  }
  // Arm motions that no checkstate guarded (an operator's line): the state machine cannot vouch
  // for what they did.
  if (vm_.motions() - motionsAtStart_ > gate_->guardedMotions())
    markUnknown(armAttributes_, "the arm moved outside any checkstate (" + request_.who + ")");
  for (state::AttrIndex a = 0; a < schema.size(); ++a)
    if (machine_->value(a) == state::kUnknown && before[a] != state::kUnknown) o.unknown.push_back(schema.attribute(a).name);
  outcome_ = std::move(o);
  reestablish();
  for (state::AttrIndex a = 0; a < schema.size(); ++a) {
    const std::string& name = schema.attribute(a).name;
    const bool listed = std::find(outcome_.unknown.begin(), outcome_.unknown.end(), name) != outcome_.unknown.end();
    if (!listed && machine_->value(a) == state::kUnknown) outcome_.unknown.push_back(name);
  }
  journalMeasured();
  json rec = {{"event", "end"}, {"execution", execution_}, {"outcome", runStateOutcome(st)}, {"who", request_.who},
              {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - startedAt_).count()}};
  if (st != vm::RunState::Finished) {
    json error = {{"failure", failureName(outcome_.failure)}, {"message", outcome_.message}, {"function", outcome_.function},
                  {"file", outcome_.file}, {"line", outcome_.line}};
    if (!outcome_.command.empty()) error["command"] = outcome_.command, error["device"] = outcome_.device;
    rec["error"] = error;
  }
  rec["unknown"] = outcome_.unknown;
  rec["reestablished"] = outcome_.reestablished;
  (void)machine_->recordSample(kExecutionKey, journalText(rec));
  if (request_.function == kLinesFunction) clearLines();
  ended_ = st;
  settling_ = true;  // reported once the journal holds it (settle())
}

void Runtime::markUnknown(std::vector<state::AttrIndex> attributes, const std::string& why) {
  for (state::AttrIndex a : attributes)
    if (machine_->value(a) != state::kUnknown) (void)machine_->overrideValue(a, state::kUnknown, why, "host");
}

std::vector<state::AttrIndex> Runtime::sensedAttributes() const {
  std::vector<state::AttrIndex> out;
  for (const std::string* name : {&options_.sensors.gripper, &options_.sensors.holding})
    if (auto a = machine_->schema().findAttribute(*name)) out.push_back(*a);
  return out;
}

// Unknown attributes that a sensor can tell are set from it, journaled as the sensor's.
void Runtime::reestablish() {
  const auto& schema = machine_->schema();
  const builtins::Sensed s = robot_.sense();
  auto set = [&](const std::string& attribute, const std::string& value, const std::string& because) {
    auto a = schema.findAttribute(attribute);
    if (!a || machine_->value(*a) != state::kUnknown) return;
    auto v = schema.findValue(*a, value);
    if (!v) return;
    if (machine_->overrideValue(*a, *v, "re-established: " + because, "sensor"))
      outcome_.reestablished.push_back(attribute + "=" + value + " (" + because + ")");
  };
  const SensorRules& r = options_.sensors;
  if (s.gripperHolds) {
    if (s.gripperHolds->empty()) set(r.gripper, r.gripperEmpty, "the gripper holds nothing");
    else set(r.gripper, *s.gripperHolds, "the gripper's width and grasp match a " + *s.gripperHolds);
  }
  if (s.dockedAtCharger && *s.dockedAtCharger) set(r.holding, r.holdingCharger, "the platform is docked at the charger");
  else if (s.armParked && *s.armParked && s.dockedAtCharger) set(r.holding, r.holdingParked, "the arm is parked, brakes on, away from the charger");
  for (const std::string& e : outcome_.reestablished) {
    const std::string name = e.substr(0, e.find('='));
    std::erase(outcome_.unknown, name);
  }
}

bool Runtime::where(void* self, uint32_t& function, uint32_t& line) {
  const Runtime& rt = *static_cast<const Runtime*>(self);
  if (!rt.vm_.depth()) return false;
  function = rt.vm_.currentFunction();
  line = rt.vm_.currentLine();
  return true;
}

void Runtime::journalNotices() {
  Told t;
  // A script's message carries where it was said; a robot's notice is placed where the VM is now.
  auto told = [&](const char* key, bool script, bool placed, uint32_t function, uint32_t line) {
    json rec = {{"text", std::string(t.notice.text.data())}, {"execution", execution_}};
    if (placed) {
      rec["function"] = loaded_->functions[function]->name;
      rec["line"] = line;
    }
    (void)machine_->recordSample(key, journalText(rec));
    t.fromScript = script;
    (void)told_.push(t);  // a front end that does not read keeps the journal's copy only
  };
  for (GuardedRobot::Message m; robot_.popMessage(m);) {
    t.notice = m.text;
    told(kMessageKey, true, m.placed, m.function, m.line);
  }
  while (robot_.nextNotice(t.notice)) told(kNoticeKey, false, vm_.depth() != 0, vm_.currentFunction(), vm_.currentLine());
}

// ---- what the robot measured ---------------------------------------------------------------

std::vector<std::pair<std::string, Eigen::Isometry3d>> Runtime::measured() const {
  std::vector<std::pair<std::string, Eigen::Isometry3d>> out;
  if (!loaded_) return out;
  const auto globals = vm_.globals();
  for (std::size_t i = 0; i < globals.size(); ++i)
    if (!globals[i].isApprox(loaded_->globalTrsfInit[i], 1e-12)) out.emplace_back(loaded_->globalTrsfNames[i], globals[i]);
  return out;
}

// Sample tracking: every change of the robot's inventory becomes a journal record, so the
// journal always holds where each tube is (every front end alike).
void Runtime::journalInventory() {
  const uint64_t revision = robot_.inventoryRevision();
  if (revision == journaledInventory_) return;
  journaledInventory_ = revision;
  (void)machine_->recordSample(kInventoryKey, robot_.inventoryJson());
}

void Runtime::journalMeasured() {
  json m = json::object();
  for (const auto& [name, pose] : measured()) m[name] = poseJson(pose);
  if (m.dump() == lastMeasured_) return;
  lastMeasured_ = m.dump();
  (void)machine_->recordSample(kMeasuredKey, json{{"transforms", m}, {"execution", execution_}, {"why", drove_ ? "the platform drove" : "measured"}}.dump());
}

void Runtime::restoreMeasured() {
  state::HistoryFilter filter;
  filter.kind = state::RecordKind::Sample;
  filter.limit = 2000;
  auto rows = machine_->history(filter);
  if (!rows) return;
  const state::Record* last = nullptr;
  for (const auto& r : *rows)
    if (r.key == kMeasuredKey) last = &r;
  if (!last) return;
  json v = json::parse(last->value, nullptr, false);
  if (!v.is_object() || !v.contains("transforms") || !v["transforms"].is_object()) return;  // another shape: nothing to restore
  if (!machine_->interruptedAtOpen().empty()) {
    // The process stopped while a function ran: the platform may have driven since.
    lastMeasured_ = "{}";
    (void)machine_->recordSample(kMeasuredKey, json{{"transforms", json::object()}, {"why", "dropped: the process stopped while a function ran"}}.dump());
    return;
  }
  lastMeasured_ = v["transforms"].dump();
  for (auto it = v["transforms"].begin(); it != v["transforms"].end(); ++it) {
    Eigen::Isometry3d pose;
    if (!poseOf(it.value(), pose)) continue;
    for (std::size_t i = 0; i < loaded_->globalTrsfNames.size(); ++i)
      if (loaded_->globalTrsfNames[i] == it.key()) vm_.setGlobal(static_cast<uint32_t>(i), pose);
  }
}

// ---- the operator --------------------------------------------------------------------------

Result<> Runtime::setAttribute(std::string_view attribute, std::string_view value, std::string_view reason, std::string_view who) {
  if (running()) return Error{ErrorCode::InUse, "the state is set while nothing runs"};
  const auto& schema = machine_->schema();
  auto a = schema.findAttribute(attribute);
  if (!a) return a.error();
  state::Value v = state::kUnknown;
  if (value != "unknown") {
    auto found = schema.findValue(*a, value);
    if (!found) return found.error();
    v = *found;
  }
  // An operator's action, answered when it is durable (or known not to be).
  if (auto r = machine_->overrideValue(*a, v, reason, who); !r) return r;
  return machine_->waitFlushed();
}

std::string Runtime::describeState() const {
  std::string s;
  const auto& schema = machine_->schema();
  for (state::AttrIndex a = 0; a < schema.size(); ++a) {
    if (!s.empty()) s += " ";
    const state::Value v = machine_->value(a);
    s += schema.attribute(a).name + "=" + (v == state::kUnknown ? std::string("unknown") : std::string(schema.valueName(a, v)));
  }
  return s;
}

}  // namespace labseq
