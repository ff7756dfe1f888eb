#include "runtime/control/engine.hpp"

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

namespace labseq::control {

namespace {
using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
constexpr const char* kExecKey = "host.execution";

// The server's error code for how an execution ended (docs/server.md).
int codeOf(Failure f) {
  switch (f) {
    case Failure::StateRefused: return code::kStateRefused;
    case Failure::DeviceFault: return code::kDeviceFault;
    case Failure::Aborted: return code::kAborted;
    default: return code::kExecutionFailed;
  }
}

int codeOf(Refused r) {
  switch (r) {
    case Refused::Busy: return code::kBusy;
    case Refused::NoSuchFunction: return code::kNoSuchFunction;
    case Refused::BadArguments: return code::kInvalidParams;
    case Refused::CheckFailed:
    case Refused::SchemaChanged: return code::kCheckRefused;
    case Refused::OperatorOnly: return code::kOperatorOnly;
    case Refused::NoLines: return code::kMethodNotFound;
    case Refused::Journal: return code::kExecutionFailed;
  }
  return code::kInternal;
}

int codeOf(ErrorCode e) {
  switch (e) {
    case ErrorCode::Invalid:
    case ErrorCode::NotFound: return code::kInvalidParams;
    case ErrorCode::InUse: return code::kBusy;
    default: return code::kInternal;
  }
}
}  // namespace

std::vector<uint64_t> WorkHistogram::snapshot() const {
  std::vector<uint64_t> out(kBuckets);
  for (std::size_t i = 0; i < kBuckets; ++i) out[i] = counts[i].load(std::memory_order_relaxed);
  return out;
}

uint64_t percentileUs(const std::vector<uint64_t>& counts, double p) {
  uint64_t total = 0;
  for (uint64_t c : counts) total += c;
  if (total == 0) return 0;
  const auto rank = static_cast<uint64_t>(std::ceil(p * static_cast<double>(total)));
  uint64_t seen = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    seen += counts[i];
    if (seen >= rank) return (i + 1) * WorkHistogram::kBucketUs;
  }
  return counts.size() * WorkHistogram::kBucketUs;
}

struct Engine::Exec {
  int64_t id = 0;
  std::string function;
  std::vector<std::string> args;
  uint32_t fn = 0;
  Clock::time_point t0, stepT0;
  std::vector<uint32_t> stepCallee;  // per statement of the invoked function: callee, or UINT32_MAX for a command
  uint32_t step = 0;                 // statements started so far
  double doneSeconds = 0;            // wall time of the completed statements
  std::string status = "running";
  json progress;                     // when it ended: the last progress snapshot
  json error;                        // set when it did not succeed
  std::string abortReason;
  uint64_t ticket = 0;  // of the invoke: the network side learns the invoker from it
};

Engine::Engine(EngineOptions options, builtins::Robot& robot, vm::Host& frames)
    : options_(std::move(options)), robot_(robot), frames_(frames) {
  for (auto& ch : channels_) ch.eventFd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
}

Engine::~Engine() {
  stop();
  for (auto& ch : channels_)
    if (ch.eventFd >= 0) ::close(ch.eventFd);
}

bool Engine::open(std::string& why) {
  rt_ = Runtime::open(options_.runtime, robot_, frames_, why);
  if (!rt_) return false;
  rt_->setObserver(&Engine::observe, this);
  journalPath_ = rt_->stateMachine().journal().path();
  journalSchema_ = rt_->stateMachine().schema();
  publishProgram();
  recover();
  statusDirty_ = true;
  return true;
}

int Engine::openChannel() {
  std::lock_guard<std::mutex> g(openMu_);
  const int n = opened_.load(std::memory_order_relaxed);
  if (n >= kMaxChannels) return -1;
  opened_.store(n + 1, std::memory_order_release);
  if (!thread_.joinable()) {  // the loop does not run yet: welcome it here
    welcomeChannels();
    flushEvents();
    return n;
  }
  while (welcomed_.load(std::memory_order_acquire) <= n) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return n;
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

// Every welcomed channel gets the event (a copy each, the last one the original).
void Engine::emit(Event&& e) {
  const int n = welcomed_.load(std::memory_order_relaxed);
  for (int i = 0; i < n; ++i) {
    Channel& ch = channels_[i];
    Event copy = i + 1 < n ? e : std::move(e);
    if (!ch.overflow.empty() || !ch.ring.push(std::move(copy))) {
      ch.overflow.push_back(std::move(copy));
      stats_.overflow.fetch_add(1, std::memory_order_relaxed);
    }
    ch.signalled = true;
  }
}

// A channel opened since the last tick: the status as it is, the program, the recovered executions.
void Engine::welcomeChannels() {
  const int opened = opened_.load(std::memory_order_acquire);
  for (int i = welcomed_.load(std::memory_order_relaxed); i < opened; ++i) {
    Channel& ch = channels_[i];
    Event st;
    st.kind = EvKind::Status;
    st.body = statusJson();
    ch.overflow.push_back(std::move(st));
    Event prog;
    prog.kind = EvKind::Program;
    prog.program = published_;
    ch.overflow.push_back(std::move(prog));
    for (const Event& x : recovered_) ch.overflow.push_back(x);
    ch.signalled = true;
    while (!ch.overflow.empty() && ch.ring.push(std::move(ch.overflow.front()))) ch.overflow.pop_front();
    welcomed_.store(i + 1, std::memory_order_release);  // its first events are in the ring
  }
}

void Engine::flushEvents() {
  const int n = welcomed_.load(std::memory_order_relaxed);
  for (int i = 0; i < n; ++i) {
    Channel& ch = channels_[i];
    while (!ch.overflow.empty() && ch.ring.push(std::move(ch.overflow.front()))) ch.overflow.pop_front();
    if (ch.signalled && ch.eventFd >= 0) {
      uint64_t one = 1;
      (void)!::write(ch.eventFd, &one, sizeof one);  // never blocks (EFD_NONBLOCK)
      ch.signalled = false;
    }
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
    // The fast path halts the robot before anything else; the estop command that follows it
    // (who, why) latches and journals it. Without one this tick (a full queue), journal it so.
    if (estop_.exchange(false, std::memory_order_acq_rel)) {
      robot_.halt();
      estopPending_ = true;
    }
    welcomeChannels();
    Command c;
    for (int n = 0; n < 64 && commands_.pop(c); ++n) handle(c);
    if (estopPending_) doEstop("emergency stop");
    const bool running = exec_ && rt_->running();
    boundary_ = false;
    if (running && rt_->settling()) {
      afterStep(rt_->resume());  // ended: reported once the journal holds it
    } else if (running && !paused_ && !latched_) {
      if (estop_.load(std::memory_order_acquire)) {
        estop_.store(false);
        doEstop("emergency stop");
      } else {
        // Ready: stopped at a statement boundary in step mode, and resumed since.
        afterStep(rt_->state() == vm::RunState::Ready ? rt_->run() : rt_->resume());
      }
    }
    for (Runtime::Told t; rt_->nextTold(t);) {
      Event n;
      n.kind = EvKind::Notice;
      n.body = {{"text", std::string(t.notice.text.data())}, {"source", t.fromScript ? "script" : "robot"}, {"execution", exec_ ? json(exec_->id) : json(nullptr)}};
      emit(std::move(n));
    }
    // One snapshot per tick at most (no journal reads: the state machine's values and the loop's
    // own counters); a progress event and the status snapshot share it.
    if (exec_ && (statusDirty_ || seconds(Clock::now() - lastProgress_) >= options_.progressInterval)) {
      lastProgress_ = Clock::now();
      Event p;
      p.kind = EvKind::Progress;
      p.body = statusJson();
      Event s;
      s.kind = EvKind::Status;
      s.body = p.body;
      emit(std::move(p));
      emit(std::move(s));
      statusDirty_ = false;
    } else if (statusDirty_) {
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
        stats_.boundaryWork.add(workUs);
      } else {
        stats_.motionTicks.fetch_add(1, std::memory_order_relaxed);
        if (over) stats_.misses.fetch_add(1, std::memory_order_relaxed);
        if (workUs > stats_.maxWorkUs.load(std::memory_order_relaxed)) stats_.maxWorkUs.store(workUs, std::memory_order_relaxed);
        stats_.motionWork.add(workUs);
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
  while (exec_ && rt_->running()) {  // the end is reported once the journal holds it
    ::usleep(1000);
    afterStep(rt_->resume());
  }
  flushEvents();
}

void Engine::handle(Command& c) {
  switch (c.kind) {
    case CmdKind::Invoke:
    case CmdKind::Exec: {
      if (latched_) return replyError(c.ticket, code::kEmergencyStop, "the emergency stop is latched (" + latchReason_ + "): reset it with estop.reset first");
      RunRequest r;
      if (c.kind == CmdKind::Exec) {
        r.lines = c.function;
        r.speed = c.speed;
        r.caller = Caller::Operator;
      } else {
        r.function = c.function;
        r.args = c.args;
        r.caller = c.flag ? Caller::Operator : Caller::ProcessControl;
      }
      r.who = c.who.empty() ? std::string("process control") : c.who;
      beginInvocation(c.ticket, r);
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
      exec_->status = "running";
      statusDirty_ = true;
      return reply(c.ticket, {{"execution", exec_->id}, {"status", "running"}});
    case CmdKind::Step:
      stepMode_ = c.flag;
      rt_->vm().setStepping(stepMode_);
      statusDirty_ = true;
      return reply(c.ticket, {{"step", stepMode_}});
    case CmdKind::Abort: {
      if (!exec_) return replyError(c.ticket, code::kNotRunning, "nothing is running");
      int64_t id = exec_->id;
      abortRunning(c.text.empty() ? "aborted by the operator" : c.text, c.who);
      return reply(c.ticket, {{"execution", id}, {"status", "aborted"}});
    }
    case CmdKind::EStop:
      doEstop(c.text.empty() ? "emergency stop" : "emergency stop: " + c.text, c.who);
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
      auto r = rt_->setAttribute(c.text, c.value, c.args.empty() ? std::string() : c.args[0], c.who);
      if (!r) return replyError(c.ticket, codeOf(r.error().code), r.error().code == ErrorCode::Io ? "the journal cannot be written: " + r.error().message : r.error().message);
      statusDirty_ = true;
      return reply(c.ticket, {{"attributes", attributesJson()}});
    }
    case CmdKind::Shutdown:
      quit_ = true;
      return reply(c.ticket, {{"shutdown", true}});
  }
}

void Engine::beginInvocation(uint64_t ticket, const RunRequest& request) {
  if (auto refused = rt_->start(request)) {
    publishProgram();
    json data = nullptr;
    if (refused->reason == Refused::CheckFailed) data = diagnosticsJson();
    if (refused->reason == Refused::Busy && exec_) data = {{"execution", exec_->id}};
    const std::string prefix = refused->reason == Refused::Busy ? "busy: " : "";
    return replyError(ticket, codeOf(refused->reason), prefix + refused->message, data);
  }
  publishProgram();
  const vm::Program& prog = *rt_->program();
  auto x = std::make_unique<Exec>();
  x->function = rt_->request().function;
  x->args = request.args;
  x->fn = static_cast<uint32_t>(prog.findFunction(x->function));
  for (const auto& in : prog.functions[x->fn]->code)
    if (in.op == vm::Op::CALL || in.op == vm::Op::CALLIF) x->stepCallee.push_back(in.b);
    else if (in.op == vm::Op::BUILTIN) x->stepCallee.push_back(UINT32_MAX);
  x->id = rt_->execution();
  x->ticket = ticket;
  x->t0 = x->stepT0 = Clock::now();
  exec_ = std::move(x);
  paused_ = false;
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
  if (st == vm::RunState::Ready && stepMode_) {  // at a statement boundary: wait for resume
    paused_ = true;
    ++pauses_;
    exec_->status = "paused";
    statusDirty_ = true;
    return;
  }
  if (st == vm::RunState::Suspended || st == vm::RunState::Ready) return;
  finish(st);
}

void Engine::abortRunning(const std::string& reason, const std::string& who) {
  if (!exec_) return;
  rt_->abort(reason, who.empty() ? "operator" : who);
  if (!rt_->running()) finish(rt_->state());  // else the loop reports it once the journal holds it
}

void Engine::doEstop(const std::string& reason, const std::string& who) {
  estopPending_ = false;
  latched_ = true;
  latchReason_ = reason;
  rt_->emergencyStop(reason, who.empty() ? "operator" : who);
  if (exec_ && !rt_->running()) finish(rt_->state());
  statusDirty_ = true;
}

// The error object of an execution that did not succeed (docs/server.md, "Errors").
json errorJson(const Outcome& o, const std::string& source) {
  json data = {{"function", o.function}, {"file", o.file}, {"line", o.line}, {"source", source}, {"where", o.where},
               {"unknown_attributes", o.unknown}, {"reestablished", o.reestablished}};
  if (o.failure == Failure::StateRefused) {
    json failures = json::array();
    for (const auto& f : o.refusal) failures.push_back({{"attribute", f.attribute}, {"value", f.value}, {"required", f.required}});
    data["failures"] = failures;
  }
  if (!o.command.empty()) {
    data["device"] = o.device;
    data["command"] = o.command;
  }
  return {{"code", codeOf(o.failure)}, {"message", o.message}, {"data", data}};
}

void Engine::finish(vm::RunState st) {
  Exec& x = *exec_;
  x.doneSeconds += seconds(Clock::now() - x.stepT0);
  if (x.step > 0 && x.step - 1 < x.stepCallee.size()) {
    uint32_t callee = x.stepCallee[x.step - 1];
    if (callee != UINT32_MAX && callee < knownStepSeconds_.size() && st == vm::RunState::Finished) knownStepSeconds_[callee] = seconds(Clock::now() - x.stepT0);
  }
  const Outcome& o = rt_->outcome();
  x.status = st == vm::RunState::Finished ? "finished" : st == vm::RunState::Aborted ? "aborted" : "failed";
  if (st != vm::RunState::Finished) {
    const vm::Program& prog = *rt_->program();
    uint32_t f = static_cast<uint32_t>(std::max(0, prog.findFunction(o.function)));
    x.error = errorJson(o, sourceLine(f, o.line));
  }
  x.progress = statusJson()["progress"];
  x.progress["status"] = x.status;
  Event e;
  e.kind = EvKind::Execution;
  e.ticket = x.ticket;
  e.body = executionJson(x);
  emit(std::move(e));
  exec_.reset();
  paused_ = false;
  statusDirty_ = true;
}

json Engine::executionJson(const Exec& x) const {
  json j = {{"execution", x.id}, {"function", x.function}, {"args", x.args}, {"status", x.status},
            {"elapsed_s", seconds(Clock::now() - x.t0)}, {"steps", x.stepCallee.size()}, {"step", x.step}};
  if (!x.error.is_null()) j["error"] = x.error;
  if (!x.progress.is_null()) j["progress"] = x.progress;  // the last progress, with the final status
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
            {"elapsed_s", elapsed}, {"pause", pauses_}};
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

namespace {

// Journal records are read back as they are: another version or a hand's edit may have given a
// field another type, which is then taken as absent rather than thrown over at startup.
std::string textOf(const json& o, const char* key, const char* otherwise = "") {
  return o.is_object() && o.contains(key) && o[key].is_string() ? o[key].get<std::string>() : otherwise;
}

std::optional<int64_t> integerOf(const json& o, const char* key) {
  if (!o.is_object() || !o.contains(key) || !o[key].is_number_integer()) return std::nullopt;
  return o[key].get<int64_t>();
}

// An end record's error as the server reports errors: the host's record names the failure kind.
json storedError(const json& e, const json& unknown) {
  if (!e.is_object()) return {{"code", code::kExecutionFailed}, {"message", e.is_string() ? e.get<std::string>() : e.dump()}};
  if (e.contains("code")) return e;
  static const std::pair<const char*, Failure> kinds[] = {{"state refused", Failure::StateRefused}, {"device fault", Failure::DeviceFault},
                                                          {"script failed", Failure::ScriptFailed}, {"aborted", Failure::Aborted},
                                                          {"journal", Failure::Journal}};
  Failure f = Failure::ScriptFailed;
  for (const auto& [name, kind] : kinds)
    if (textOf(e, "failure") == name) f = kind;
  json data = {{"function", textOf(e, "function")}, {"file", textOf(e, "file")}, {"line", integerOf(e, "line").value_or(0)}, {"unknown_attributes", unknown}};
  if (e.contains("command")) data["command"] = e["command"], data["device"] = textOf(e, "device");
  return {{"code", codeOf(f)}, {"message", textOf(e, "message")}, {"data", data}};
}

}  // namespace

void Engine::recover() {
  // Executions from the journal: a start without an end was running when the server stopped.
  auto& sm = rt_->stateMachine();
  state::HistoryFilter filter;
  filter.kind = state::RecordKind::Sample;
  filter.limit = -1;
  auto rows = sm.history(filter);
  if (!rows) return;
  struct Found {
    json start, end;
  };
  std::vector<std::pair<int64_t, Found>> found;
  for (const auto& r : *rows) {
    if (r.key != kExecKey) continue;
    json v = json::parse(r.value, nullptr, false);
    if (!v.is_object()) continue;
    if (textOf(v, "event") == "start") {
      found.push_back({r.seq, {v, nullptr}});
    } else if (auto execution = integerOf(v, "execution"); textOf(v, "event") == "end" && execution) {
      for (auto& f : found)
        if (f.first == *execution) f.second.end = v;
    }
  }
  json interruptedFunctions = json::array();
  for (const auto& r : sm.interruptedAtOpen()) interruptedFunctions.push_back(r.function);
  std::size_t from = found.size() > 100 ? found.size() - 100 : 0;
  for (std::size_t i = from; i < found.size(); ++i) {
    auto& [id, f] = found[i];
    json x = {{"execution", id}, {"function", textOf(f.start, "function")}, {"args", f.start.value("args", json::array())}, {"recovered", true}};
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
      (void)sm.recordSample(kExecKey, rec.dump(-1, ' ', false, json::error_handler_t::replace));
    } else {
      x["status"] = textOf(f.end, "outcome", "finished");
      if (f.end.contains("error")) x["error"] = storedError(f.end["error"], f.end.value("unknown", json::array()));
      if (f.end.contains("seconds")) x["elapsed_s"] = f.end["seconds"];
    }
    Event e;
    e.kind = EvKind::Execution;
    e.body = std::move(x);
    recovered_.push_back(std::move(e));
  }
}

}  // namespace labseq::control
