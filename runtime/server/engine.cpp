#include "runtime/server/engine.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <pthread.h>
#include <sched.h>
#include <sys/eventfd.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "lang/diagnostics.hpp"
#include "runtime/journaled_gate.hpp"

namespace labseq::server {

namespace {
using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
constexpr const char* kExecKey = "server.execution";
constexpr const char* kReplFunction = "__repl";
}  // namespace

// The VM's gate: the journaled gate, plus what a refusal was about (for the error's data).
class Engine::Gate : public vm::StateGate {
 public:
  explicit Gate(state::StateMachine& m) : inner(m), machine_(m) {}
  bool require(uint32_t function, const vm::Rule& rule, vm::ErrorText& why) override {
    if (inner.require(function, rule, why)) return true;
    refused = true;
    refusedFunction = function;
    failures.clear();
    for (auto [a, v] : rule.requires_) {
      state::Value cur = machine_.value(a);
      if (cur != v) failures.push_back({a, cur, v});
    }
    return false;
  }
  void complete(uint32_t function, const vm::Rule& rule) override { inner.complete(function, rule); }
  void interrupted(uint32_t function, const vm::Rule& rule, std::string_view why) override { inner.interrupted(function, rule, why); }

  JournaledGate inner;
  bool refused = false;
  uint32_t refusedFunction = 0;
  struct Failure {
    uint16_t attr;
    state::Value current, required;
  };
  std::vector<Failure> failures;

 private:
  state::StateMachine& machine_;
};

struct Engine::Exec {
  int64_t id = 0;
  std::string function;
  std::vector<std::string> args;
  bool repl = false;
  uint32_t fn = 0;
  Clock::time_point t0, stepT0;
  std::vector<uint32_t> stepCallee;  // per statement of the invoked function: callee, or UINT32_MAX for a command
  uint32_t step = 0;                 // statements started so far
  double doneSeconds = 0;            // wall time of the completed statements
  vm::EventKind lastKind = vm::EventKind::Started;
  uint16_t lastBuiltin = 0;
  bool failed = false;
  uint32_t failFunction = 0, failLine = 0;
  std::string failMessage;
  std::string status = "running";
  json error;                        // set when it did not succeed
  std::string abortReason;
  uint64_t ticket = 0;  // of the invoke: the network side learns the invoker from it
};

Engine::Engine(EngineOptions options, const vm::BuiltinTable& builtins, builtins::Robot* robot, vm::Host& host)
    : options_(std::move(options)), builtins_(builtins), robot_(robot), host_(host) {
  eventFd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
}

Engine::~Engine() {
  stop();
  if (eventFd_ >= 0) ::close(eventFd_);
}

bool Engine::open(std::string& why) {
  RuntimeOptions ro = options_.runtime;
  if (!options_.scratchDir.empty()) {
    ::mkdir(options_.scratchDir.c_str(), 0700);
    std::ofstream(options_.scratchDir + "/repl.seq", std::ios::trunc) << "# labseq repl: the line being run is written here\n";
    ro.roots.push_back(options_.scratchDir);
  }
  rt_ = Runtime::open(std::move(ro), builtins_, host_, why);
  if (!rt_) return false;
  auto program = rt_->database().lastGood();
  setupProgram_ = program;
  if (options_.setup && !options_.setup(*program, why)) return false;
  gate_ = std::make_unique<Gate>(rt_->stateMachine());
  rt_->vm().setGate(gate_.get());
  rt_->vm().setObserver(&Engine::observe, this);
  publishProgram();
  recover();
  Event st;  // the first snapshot is there before the first client
  st.kind = EvKind::Status;
  st.body = statusJson();
  emit(std::move(st));
  statusDirty_ = true;
  return true;
}

void Engine::start() {
  if (thread_.joinable()) return;
  quit_ = false;
  thread_ = std::thread([this] { loop(); });
}

void Engine::stop() {
  if (!thread_.joinable()) return;
  quit_ = true;
  thread_.join();
}

// ---- events ----------------------------------------------------------------------------------

void Engine::emit(Event&& e) {
  if (!overflow_.empty() || !events_.push(std::move(e))) {
    overflow_.push_back(std::move(e));
    stats_.overflow.fetch_add(1, std::memory_order_relaxed);
  }
  signalled_ = true;
}

void Engine::flushEvents() {
  while (!overflow_.empty() && events_.push(std::move(overflow_.front()))) overflow_.pop_front();
  if (signalled_ && eventFd_ >= 0) {
    uint64_t one = 1;
    (void)!::write(eventFd_, &one, sizeof one);  // never blocks (EFD_NONBLOCK)
    signalled_ = false;
  }
}

void Engine::reply(uint64_t ticket, json result) {
  Event e;
  e.kind = EvKind::Reply;
  e.ticket = ticket;
  e.body = std::move(result);
  emit(std::move(e));
}

void Engine::replyError(uint64_t ticket, int code, std::string message, json data) {
  Event e;
  e.kind = EvKind::Reply;
  e.ticket = ticket;
  e.ok = false;
  e.error = {code, std::move(message), std::move(data)};
  emit(std::move(e));
}

void Engine::publishProgram() {
  auto p = rt_->database().lastGood();
  if (p == published_) return;
  published_ = p;
  knownStepSeconds_.resize(p ? p->functions.size() : 0, 0.0);
  Event e;
  e.kind = EvKind::Program;
  e.program = p;
  emit(std::move(e));
}

json Engine::diagnosticsJson() const {
  std::ostringstream out;
  lang::printDiagnostics(out, rt_->database().sources(), rt_->database().diagnostics(), lang::DiagnosticFormat::Json);
  json j = json::parse(out.str(), nullptr, false);
  return j.is_discarded() ? json::object() : j;
}

json Engine::attributesJson() const {
  json out = json::object();
  const auto& sm = rt_->stateMachine();
  const auto& schema = sm.schema();
  for (state::AttrIndex a = 0; a < schema.size(); ++a) {
    state::Value v = sm.value(a);
    out[schema.attribute(a).name] = v == state::kUnknown ? std::string("unknown") : std::string(schema.valueName(a, v));
  }
  return out;
}

std::string Engine::deviceOf(uint16_t builtin) const {
  if (builtin >= builtins_.size()) return "robot";
  const std::string& name = builtins_.at(builtin).signature.name;
  std::string word = name.substr(0, name.find(' '));
  if (word == "mobile") return "platform";
  if (word == "open" || word == "close") return "gripper";
  if (word == "centerregion" || word == "centermodel" || word == "confirmmodel" || word == "selectslot") return "camera";
  if (word == "readbarcode") return "scanner";
  if (word == "wait" || word == "message" || word == "fail") return "script";
  return "arm";  // move movej fmove circle arm pushspeed popspeed
}

std::string Engine::sourceLine(uint32_t function, uint32_t line) const {
  const auto& sources = rt_->database().sources();
  const vm::Program* p = rt_->program();
  if (!p || function >= p->functions.size()) return {};
  const std::string& file = p->functions[function]->file;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const lang::SourceFile* f = sources.file(static_cast<uint32_t>(i));
    if (f && f->path() == file) {
      std::string_view text = f->text();
      uint32_t n = 1;
      std::size_t pos = 0;
      while (n < line && pos < text.size()) {
        std::size_t nl = text.find('\n', pos);
        if (nl == std::string_view::npos) return {};
        pos = nl + 1;
        ++n;
      }
      std::size_t end = text.find('\n', pos);
      std::string s(text.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos));
      std::size_t b = s.find_first_not_of(" \t");
      return lang::printableLine(b == std::string::npos ? std::string() : s.substr(b));
    }
  }
  return {};
}

// ---- the observer (loop thread, inside run/resume) -------------------------------------------

void Engine::observe(void* self, const vm::Event& e) {
  auto* eng = static_cast<Engine*>(self);
  eng->boundary_ = true;
  Exec* x = eng->exec_.get();
  if (!x) return;
  auto now = Clock::now();
  bool newStep = (e.kind == vm::EventKind::CallEnter && e.depth == 2) || (e.kind == vm::EventKind::BuiltinStart && e.depth == 1);
  if (newStep) {
    if (x->step > 0) {
      double d = seconds(now - x->stepT0);
      x->doneSeconds += d;
      uint32_t callee = x->step - 1 < x->stepCallee.size() ? x->stepCallee[x->step - 1] : UINT32_MAX;
      if (callee != UINT32_MAX && callee < eng->knownStepSeconds_.size()) eng->knownStepSeconds_[callee] = d;
    }
    ++x->step;
    x->stepT0 = now;
    eng->statusDirty_ = true;
  }
  if (e.kind == vm::EventKind::BuiltinStart) x->lastBuiltin = e.builtin;
  if (e.kind == vm::EventKind::BuiltinEnd && eng->stepMode_) eng->pauseAfterStatement_ = true;
  if (e.kind == vm::EventKind::Failed) {
    x->failed = true;
    x->failFunction = e.function;
    x->failLine = e.line;
    x->failMessage = std::string(e.message);
    if (x->lastKind != vm::EventKind::BuiltinEnd) x->lastBuiltin = UINT16_MAX;
  }
  x->lastKind = e.kind;
}

// ---- the loop ---------------------------------------------------------------------------------

void Engine::loop() {
  if (options_.realtimePriority > 0) {
    sched_param sp{};
    sp.sched_priority = options_.realtimePriority;
    realtime_ = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp) == 0;
  }
  const bool paced = options_.tick > 0;
  const auto period = std::chrono::nanoseconds(static_cast<int64_t>(options_.tick * 1e9));
  auto next = Clock::now();
  while (!quit_.load(std::memory_order_acquire)) {
    const auto tickStart = Clock::now();
    if (paced) {
      auto late = std::chrono::duration_cast<std::chrono::microseconds>(tickStart - next).count();
      if (late > 0 && static_cast<uint64_t>(late) > stats_.maxLateUs.load(std::memory_order_relaxed)) stats_.maxLateUs.store(static_cast<uint64_t>(late), std::memory_order_relaxed);
    }
    if (estop_.exchange(false, std::memory_order_acq_rel)) doEstop("emergency stop");
    Command c;
    for (int n = 0; n < 64 && commands_.pop(c); ++n) handle(c);
    const bool running = exec_ && rt_->state() == vm::RunState::Suspended;
    boundary_ = false;
    if (running && !paused_ && !latched_) {
      if (estop_.load(std::memory_order_acquire)) {
        estop_.store(false);
        doEstop("emergency stop");
      } else {
        afterStep(rt_->resume());
      }
    }
    if (exec_ && (statusDirty_ || seconds(Clock::now() - lastProgress_) >= options_.progressInterval)) {
      lastProgress_ = Clock::now();
      Event p;
      p.kind = EvKind::Progress;
      p.body = statusJson();
      emit(std::move(p));
      statusDirty_ = true;  // the snapshot follows
    }
    if (statusDirty_) {
      Event s;
      s.kind = EvKind::Status;
      s.body = statusJson();
      emit(std::move(s));
      statusDirty_ = false;
    }
    flushEvents();
    const auto workEnd = Clock::now();
    stats_.ticks.fetch_add(1, std::memory_order_relaxed);
    auto workUs = static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(workEnd - tickStart).count());
    if (running) {
      stats_.runningTicks.fetch_add(1, std::memory_order_relaxed);
      const bool over = paced && workEnd - tickStart > period;
      if (boundary_ || !exec_) {
        stats_.boundaryTicks.fetch_add(1, std::memory_order_relaxed);
        if (over) stats_.boundaryOverruns.fetch_add(1, std::memory_order_relaxed);
        if (workUs > stats_.maxBoundaryWorkUs.load(std::memory_order_relaxed)) stats_.maxBoundaryWorkUs.store(workUs, std::memory_order_relaxed);
      } else {
        stats_.motionTicks.fetch_add(1, std::memory_order_relaxed);
        if (over) stats_.misses.fetch_add(1, std::memory_order_relaxed);
        if (workUs > stats_.maxWorkUs.load(std::memory_order_relaxed)) stats_.maxWorkUs.store(workUs, std::memory_order_relaxed);
      }
    }
    if (paced) {
      next += period;
      if (next < workEnd) next = workEnd;  // overrun: start the next tick at once, do not try to catch up
      auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(next.time_since_epoch()).count();
      timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
      while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
    } else if (!running) {
      ::usleep(1000);  // unpaced and idle: do not spin
    }
  }
  if (exec_) abortRunning("the server is shutting down");
  flushEvents();
}

void Engine::handle(Command& c) {
  switch (c.kind) {
    case CmdKind::Invoke:
    case CmdKind::Exec: {
      if (latched_) return replyError(c.ticket, code::kEmergencyStop, "the emergency stop is latched (" + latchReason_ + "): reset it with estop.reset first");
      if (exec_) return replyError(c.ticket, code::kBusy, "busy: '" + exec_->function + "' (execution " + std::to_string(exec_->id) + ") is running; one function at a time");
      if (c.kind == CmdKind::Exec) {
        if (options_.scratchDir.empty()) return replyError(c.ticket, code::kMethodNotFound, "this server does not run single lines (no scratch directory)");
        std::ofstream f(options_.scratchDir + "/repl.seq", std::ios::trunc);
        f << "function " << kReplFunction << "\n";
        if (c.speed != 1) f << "pushspeed " << c.speed << "\n";
        f << c.function << "\n";
        if (c.speed != 1) f << "popspeed\n";
        f << "end\n";
        f.close();
        std::vector<std::string> none;
        beginInvocation(c.ticket, kReplFunction, none, true);
        return;
      }
      beginInvocation(c.ticket, c.function, c.args, false);
      return;
    }
    case CmdKind::Pause:
      if (!exec_) return replyError(c.ticket, code::kNotRunning, "nothing is running");
      paused_ = true;
      exec_->status = "paused";
      statusDirty_ = true;
      return reply(c.ticket, {{"execution", exec_->id}, {"status", "paused"}});
    case CmdKind::Resume:
      if (latched_) return replyError(c.ticket, code::kEmergencyStop, "the emergency stop is latched: reset it with estop.reset first");
      if (!exec_) return replyError(c.ticket, code::kNotRunning, "nothing is running");
      paused_ = false;
      pauseAfterStatement_ = false;
      exec_->status = "running";
      statusDirty_ = true;
      return reply(c.ticket, {{"execution", exec_->id}, {"status", "running"}});
    case CmdKind::Step:
      stepMode_ = c.flag;
      statusDirty_ = true;
      return reply(c.ticket, {{"step", stepMode_}});
    case CmdKind::Abort: {
      if (!exec_) return replyError(c.ticket, code::kNotRunning, "nothing is running");
      int64_t id = exec_->id;
      abortRunning(c.text.empty() ? "aborted by the operator" : c.text);
      return reply(c.ticket, {{"execution", id}, {"status", "aborted"}});
    }
    case CmdKind::EStop:
      doEstop(c.text.empty() ? "emergency stop" : "emergency stop: " + c.text);
      return reply(c.ticket, {{"estop", true}, {"reason", latchReason_}});
    case CmdKind::EStopReset:
      if (!latched_) return reply(c.ticket, {{"estop", false}});
      latched_ = false;
      latchReason_.clear();
      statusDirty_ = true;
      return reply(c.ticket, {{"estop", false}});
    case CmdKind::Reload: {
      if (exec_) return replyError(c.ticket, code::kBusy, "busy: reload waits until '" + exec_->function + "' has ended");
      bool ok = rt_->database().refresh();
      publishProgram();
      json d = diagnosticsJson();
      const auto& st = rt_->database().stats();
      d["ok"] = ok;
      d["files_reparsed"] = st.filesReparsed;
      d["functions_compiled"] = st.functionsCompiled;
      return reply(c.ticket, d);
    }
    case CmdKind::StateSet: {
      if (exec_) return replyError(c.ticket, code::kBusy, "busy: the state is set while nothing runs");
      auto& sm = rt_->stateMachine();
      auto a = sm.schema().findAttribute(c.text);
      if (!a) return replyError(c.ticket, code::kInvalidParams, a.error().message);
      state::Value v = state::kUnknown;
      if (c.value != "unknown") {
        auto found = sm.schema().findValue(*a, c.value);
        if (!found) return replyError(c.ticket, code::kInvalidParams, found.error().message);
        v = *found;
      }
      auto r = sm.overrideValue(*a, v, c.args.empty() ? std::string() : c.args[0], c.who);
      if (!r) return replyError(c.ticket, code::kInvalidParams, r.error().message);
      statusDirty_ = true;
      return reply(c.ticket, {{"attributes", attributesJson()}});
    }
    case CmdKind::Journal: {
      state::HistoryFilter filter;
      filter.limit = c.limit;
      if (!c.text.empty()) {
        filter.kind = state::parseKind(c.text);
        if (!filter.kind) return replyError(c.ticket, code::kInvalidParams, "unknown journal record kind '" + c.text + "'");
      }
      auto rows = rt_->stateMachine().journal().history(filter);
      if (!rows) return replyError(c.ticket, code::kInternal, rows.error().message);
      json out = json::array();
      for (const auto& r : *rows) {
        json j = {{"seq", r.seq}, {"time_ns", r.timeNs}, {"kind", std::string(state::to_string(r.kind))}, {"text", state::formatRecord(r)}};
        if (!r.function.empty()) j["function"] = r.function;
        if (r.outcome) j["outcome"] = std::string(state::to_string(*r.outcome));
        if (r.invocation) j["invocation"] = r.invocation;
        if (!r.attribute.empty()) j["attribute"] = r.attribute;
        if (!r.key.empty()) j["key"] = r.key, j["value"] = json::parse(r.value, nullptr, false);
        if (!r.message.empty()) j["message"] = r.message;
        out.push_back(std::move(j));
      }
      return reply(c.ticket, {{"records", out}});
    }
    case CmdKind::Shutdown:
      quit_ = true;
      return reply(c.ticket, {{"shutdown", true}});
  }
}

void Engine::beginInvocation(uint64_t ticket, const std::string& function, const std::vector<std::string>& args, bool repl) {
  if (!rt_->start(function, args)) {
    std::string why(rt_->error());
    publishProgram();
    if (repl) std::ofstream(options_.scratchDir + "/repl.seq", std::ios::trunc) << "# labseq repl\n";
    if (!rt_->database().program() && !rt_->database().diagnostics().all().empty() && why.rfind("refused", 0) == 0) {
      json data = diagnosticsJson();
      return replyError(ticket, code::kCheckRefused, why, data);
    }
    auto p = rt_->database().program();
    if (p && p->findFunction(function) < 0) return replyError(ticket, code::kNoSuchFunction, why);
    if (why.rfind("busy", 0) == 0) return replyError(ticket, code::kBusy, why);
    return replyError(ticket, code::kInvalidParams, why);
  }
  publishProgram();
  const vm::Program& prog = *rt_->program();
  auto x = std::make_unique<Exec>();
  x->function = repl ? std::string(kReplFunction) : function;
  x->args = args;
  x->repl = repl;
  x->fn = static_cast<uint32_t>(prog.findFunction(function));
  for (const auto& in : prog.functions[x->fn]->code)
    if (in.op == vm::Op::CALL || in.op == vm::Op::CALLIF) x->stepCallee.push_back(in.b);
    else if (in.op == vm::Op::BUILTIN) x->stepCallee.push_back(UINT32_MAX);
  json rec = {{"event", "start"}, {"function", x->function}, {"args", args}};
  auto seq = rt_->stateMachine().recordSample(kExecKey, rec.dump());
  if (!seq) {
    rt_->abort("the journal cannot be written: " + seq.error().message);
    return replyError(ticket, code::kExecutionFailed, "the journal cannot be written: " + seq.error().message);
  }
  x->id = *seq;
  x->ticket = ticket;
  x->t0 = x->stepT0 = Clock::now();
  std::string joined;
  for (auto& a : args) joined += (joined.empty() ? "" : " ") + a;
  gate_->inner.setProgram(&prog, joined);
  gate_->inner.aborting = false;
  gate_->refused = false;
  rt_->vm().setGate(gate_.get());
  exec_ = std::move(x);
  paused_ = false;
  pauseAfterStatement_ = false;
  Event e;
  e.kind = EvKind::Execution;
  e.ticket = ticket;
  e.body = executionJson(*exec_);
  emit(std::move(e));
  int64_t id = exec_->id;
  statusDirty_ = true;
  afterStep(rt_->run());
  reply(ticket, {{"execution", id}, {"status", exec_ ? exec_->status : std::string("ended")}});
  if (exec_) {  // the first step is reported even if it ends within this tick
    Event p;
    p.kind = EvKind::Progress;
    p.body = statusJson();
    emit(std::move(p));
    lastProgress_ = Clock::now();
  }
}

void Engine::afterStep(vm::RunState st) {
  if (!exec_) return;
  if (st == vm::RunState::Suspended) {
    if (!gate_->inner.journalError().empty()) {
      abortRunning("the journal cannot be written: " + gate_->inner.journalError());
      return;
    }
    if (pauseAfterStatement_) {
      pauseAfterStatement_ = false;
      paused_ = true;
      exec_->status = "paused";
      statusDirty_ = true;
    }
    return;
  }
  finish(st);
}

void Engine::abortRunning(const std::string& reason) {
  if (!exec_) return;
  exec_->abortReason = reason;
  gate_->inner.aborting = true;
  rt_->abort(reason);
  finish(rt_->state());
}

void Engine::doEstop(const std::string& reason) {
  latched_ = true;
  latchReason_ = reason;
  if (exec_) abortRunning(reason);
  else if (robot_) robot_->halt();
  statusDirty_ = true;
}

void Engine::finish(vm::RunState st) {
  Exec& x = *exec_;
  const vm::Program& prog = *rt_->program();
  x.doneSeconds += seconds(Clock::now() - x.stepT0);
  if (x.step > 0 && x.step - 1 < x.stepCallee.size()) {
    uint32_t callee = x.stepCallee[x.step - 1];
    if (callee != UINT32_MAX && callee < knownStepSeconds_.size() && st == vm::RunState::Finished) knownStepSeconds_[callee] = seconds(Clock::now() - x.stepT0);
  }
  std::string outcome;
  if (st == vm::RunState::Finished) {
    outcome = x.status = "finished";
  } else if (st == vm::RunState::Aborted) {
    outcome = x.status = "aborted";
    x.error = {{"code", code::kAborted}, {"message", x.abortReason.empty() ? std::string(rt_->error()) : x.abortReason}};
    if (robot_) robot_->halt();
  } else {
    outcome = x.status = "failed";
    if (robot_) robot_->halt();  // whatever moved comes to rest
    std::string fnName = x.failFunction < prog.functions.size() ? prog.functions[x.failFunction]->name : std::string();
    std::string file = x.failFunction < prog.functions.size() ? prog.functions[x.failFunction]->file : std::string();
    json data = {{"function", fnName}, {"file", file}, {"line", x.failLine}, {"source", sourceLine(x.failFunction, x.failLine)}};
    if (gate_->refused) {
      const auto& schema = rt_->stateMachine().schema();
      json failures = json::array();
      for (const auto& f : gate_->failures)
        failures.push_back({{"attribute", schema.attribute(f.attr).name},
                            {"value", f.current == state::kUnknown ? std::string("unknown") : std::string(schema.valueName(f.attr, f.current))},
                            {"required", std::string(schema.valueName(f.attr, f.required))}});
      data["failures"] = failures;
      if (gate_->refusedFunction < prog.functions.size()) data["function"] = prog.functions[gate_->refusedFunction]->name;
      x.error = {{"code", code::kStateRefused}, {"message", x.failMessage}, {"data", data}};
    } else if (x.lastBuiltin != UINT16_MAX) {
      data["device"] = deviceOf(x.lastBuiltin);
      data["command"] = builtins_.at(x.lastBuiltin).signature.name;
      x.error = {{"code", code::kDeviceFault}, {"message", x.failMessage}, {"data", data}};
    } else {
      x.error = {{"code", code::kExecutionFailed}, {"message", x.failMessage}, {"data", data}};
    }
  }
  json rec = {{"event", "end"}, {"execution", x.id}, {"outcome", outcome}, {"seconds", x.doneSeconds}};
  if (!x.error.is_null()) rec["error"] = x.error;
  (void)rt_->stateMachine().recordSample(kExecKey, rec.dump());
  Event e;
  e.kind = EvKind::Execution;
  e.ticket = x.ticket;
  e.body = executionJson(x);
  emit(std::move(e));
  if (x.repl) std::ofstream(options_.scratchDir + "/repl.seq", std::ios::trunc) << "# labseq repl\n";
  exec_.reset();
  paused_ = false;
  pauseAfterStatement_ = false;
  statusDirty_ = true;
}

json Engine::executionJson(const Exec& x) const {
  json j = {{"execution", x.id}, {"function", x.function}, {"args", x.args}, {"status", x.status},
            {"elapsed_s", seconds(Clock::now() - x.t0)}, {"steps", x.stepCallee.size()}, {"step", x.step}};
  if (!x.error.is_null()) j["error"] = x.error;
  return j;
}

json Engine::statusJson() {
  json s = {{"state", latched_ ? "estopped" : !exec_ ? "idle" : paused_ ? "paused" : "running"},
            {"estop", latched_},
            {"step_mode", stepMode_},
            {"attributes", attributesJson()},
            {"loop", {{"tick_s", options_.tick},
                      {"ticks", stats_.ticks.load()},
                      {"motion_ticks", stats_.motionTicks.load()},
                      {"misses", stats_.misses.load()},
                      {"max_work_us", stats_.maxWorkUs.load()},
                      {"boundary_overruns", stats_.boundaryOverruns.load()},
                      {"max_boundary_work_us", stats_.maxBoundaryWorkUs.load()}}}};
  if (latched_) s["estop_reason"] = latchReason_;
  if (!exec_) {
    s["execution"] = nullptr;
    return s;
  }
  const Exec& x = *exec_;
  const vm::Program& prog = *rt_->program();
  auto now = Clock::now();
  double elapsed = seconds(now - x.t0);
  json p = {{"execution", x.id}, {"function", x.function}, {"status", x.status}, {"step", x.step}, {"steps", x.stepCallee.size()},
            {"elapsed_s", elapsed}};
  uint32_t fn = rt_->vm().depth() ? rt_->vm().currentFunction() : x.fn;
  if (fn < prog.functions.size()) {
    p["current"] = prog.functions[fn]->name;
    p["line"] = rt_->vm().currentLine();
  }
  if (x.step >= 1 && x.step - 1 < x.stepCallee.size() && x.stepCallee[x.step - 1] != UINT32_MAX) p["action"] = prog.functions[x.stepCallee[x.step - 1]]->name;
  // Remaining time: the measured duration of each remaining step's function where known (from an
  // earlier run in this server), else the mean of this run's completed steps.
  const std::size_t steps = x.stepCallee.size();
  double mean = x.step > 1 ? x.doneSeconds / (x.step - 1) : 0;
  bool estimable = true;
  double remaining = 0;
  for (std::size_t i = x.step ? x.step - 1 : 0; i < steps; ++i) {
    uint32_t callee = x.stepCallee[i];
    double expected = callee != UINT32_MAX && callee < knownStepSeconds_.size() ? knownStepSeconds_[callee] : 0;
    if (expected <= 0) {
      if (mean <= 0) estimable = false;
      expected = mean;
    }
    if (i + 1 == x.step) expected = std::max(0.0, expected - seconds(now - x.stepT0));
    remaining += expected;
  }
  p["fraction"] = steps ? static_cast<double>(x.step ? x.step - 1 : 0) / static_cast<double>(steps) : 0.0;
  p["remaining_s"] = estimable ? json(remaining) : json(nullptr);
  s["execution"] = x.id;
  s["progress"] = p;
  return s;
}

void Engine::recover() {
  // Executions from the journal: a start without an end was running when the server stopped.
  auto& sm = rt_->stateMachine();
  state::HistoryFilter filter;
  filter.kind = state::RecordKind::Sample;
  filter.limit = -1;
  auto rows = sm.journal().history(filter);
  if (!rows) return;
  struct Found {
    json start, end;
  };
  std::vector<std::pair<int64_t, Found>> found;
  for (const auto& r : *rows) {
    if (r.key != kExecKey) continue;
    json v = json::parse(r.value, nullptr, false);
    if (!v.is_object()) continue;
    if (v.value("event", "") == "start") {
      found.push_back({r.seq, {v, nullptr}});
    } else if (v.value("event", "") == "end" && v.contains("execution")) {
      for (auto& f : found)
        if (f.first == v["execution"].get<int64_t>()) f.second.end = v;
    }
  }
  json interruptedFunctions = json::array();
  for (const auto& r : sm.interruptedAtOpen()) interruptedFunctions.push_back(r.function);
  std::size_t from = found.size() > 100 ? found.size() - 100 : 0;
  for (std::size_t i = from; i < found.size(); ++i) {
    auto& [id, f] = found[i];
    json x = {{"execution", id}, {"function", f.start.value("function", "")}, {"args", f.start.value("args", json::array())}, {"recovered", true}};
    if (f.end.is_null()) {
      x["status"] = "interrupted";
      json unknown = json::array();
      const auto& schema = sm.schema();
      for (state::AttrIndex a = 0; a < schema.size(); ++a)
        if (sm.value(a) == state::kUnknown) unknown.push_back(schema.attribute(a).name);
      x["error"] = {{"code", code::kInterrupted},
                    {"message", "the server stopped while this function ran; the functions it was in are closed as interrupted and their changes are unknown"},
                    {"data", {{"interrupted", interruptedFunctions}, {"unknown_attributes", unknown}}}};
      json rec = {{"event", "end"}, {"execution", id}, {"outcome", "interrupted"}, {"error", x["error"]}};
      (void)sm.recordSample(kExecKey, rec.dump());
    } else {
      x["status"] = f.end.value("outcome", "finished");
      if (f.end.contains("error")) x["error"] = f.end["error"];
      if (f.end.contains("seconds")) x["elapsed_s"] = f.end["seconds"];
    }
    Event e;
    e.kind = EvKind::Execution;
    e.body = std::move(x);
    emit(std::move(e));
  }
}

}  // namespace labseq::server
