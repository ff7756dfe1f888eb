#pragma once
// The realtime VM. Everything it needs is allocated when it is created (or when a program is
// loaded); invoking, running, resuming and aborting a function allocate nothing.
//
// A function runs until a builtin returns Running (a motion): the VM then suspends and the
// runtime's loop calls resume() each tick until the builtin has Succeeded or Failed. It also
// suspends before a command that moves while the state gate's journal is still writing
// (StateGate::durable), and starts the command at a later resume(). No native
// stack is held across a motion, so abort() can stop an invocation at any instruction.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "runtime/vm/builtin.hpp"
#include "runtime/vm/bytecode.hpp"

namespace labseq::vm {

// The argument value of a parameter: a number (SI), or an index (device, color, absolute trsf slot).
struct Value {
  double number = 0;
  uint32_t index = 0;
};

// What the embedding runtime provides to position equations.
class Host {
 public:
  virtual ~Host() = default;
  // The device's frame in the arm base frame now: its nominal frame composed with the deviation the
  // platform reported when it stopped at the device's station.
  virtual Eigen::Isometry3d deviceFrame(uint32_t device) = 0;
};

enum class Durability : uint8_t { Durable, Pending, Failed };

// The live state machine as the VM sees it (implemented over the journal by the runtime).
class StateGate {
 public:
  virtual ~StateGate() = default;
  // Before a command that moves or drives: is the state that allows it durable? Pending suspends
  // the VM before the command (resume() asks again); Failed fails the invocation with `why`.
  virtual Durability durable(ErrorText& why) {
    (void)why;
    return Durability::Durable;
  }
  // CHECKSTATE: test the REQUIRES; false refuses the invocation with `why` filled in.
  virtual bool require(uint32_t function, const Rule& rule, ErrorText& why) = 0;
  // The function returned normally: apply its CHANGES.
  virtual void complete(uint32_t function, const Rule& rule) = 0;
  // The function passed its checkstate but did not complete (failed or aborted): its CHANGES are unknown.
  virtual void interrupted(uint32_t function, const Rule& rule, std::string_view why) = 0;
};

enum class EventKind : uint8_t { Started, CallEnter, CallReturn, BuiltinStart, BuiltinEnd, Finished, Failed, Aborted };

struct Event {
  EventKind kind;
  uint32_t function;  // the function whose code is running
  uint32_t line;
  uint16_t builtin;   // BuiltinStart / BuiltinEnd
  uint16_t depth;
  std::string_view message;  // Failed / Aborted
};

using Observer = void (*)(void* user, const Event& event);

enum class RunState : uint8_t { Idle, Ready, Suspended, Finished, Failed, Aborted };
const char* runStateName(RunState s);

struct Limits {
  uint32_t maxDepth = 32;             // nested calls
  uint64_t maxInstructions = 10'000'000;  // per invocation; stops a runaway call tree
};

struct Frame {
  const Function* fn = nullptr;
  uint32_t function = 0;
  uint32_t pc = 0;
  uint32_t paramBase = 0;
  uint32_t localBase = 0;
  bool ruleActive = false;  // passed its checkstate and has not returned
};

class Vm {
 public:
  Vm(const BuiltinTable& builtins, Host& host, StateGate* gate = nullptr, Limits limits = {});

  // Loads a program (allocates its slots). Refused (false, with why) while an invocation is
  // active, and for a program compiled against another builtin table: every command's name and
  // signature must match the registered table's.
  bool load(std::shared_ptr<const Program> program, ErrorText& why);
  const Program& program() const { return *program_; }

  void setObserver(Observer observer, void* user) { observer_ = observer; observerUser_ = user; }
  // Step mode: run() and resume() return Ready after every command that ended (a statement
  // boundary); run() goes on from there.
  void setStepping(bool on) { stepping_ = on; }
  bool stepping() const { return stepping_; }
  void setGate(StateGate* gate) { gate_ = gate; }

  // Prepares an invocation; the arguments must match the function's parameters (kinds were
  // checked by whoever built them: the runtime's argument parser).
  bool invoke(uint32_t function, std::span<const Value> args);
  // Runs until the invocation suspends, finishes or fails.
  RunState run();
  // While suspended: polls the running builtin once, and runs on if it is done.
  RunState resume();
  // Stops the invocation: halts the running builtin, unwinds, marks interrupted rules' CHANGES unknown.
  void abort(std::string_view reason);

  RunState state() const { return state_; }
  std::string_view error() const { return error_.view(); }
  ErrorText& errorText() { return error_; }
  uint64_t instructionsExecuted() const { return executed_; }
  // Commands that move the robot or a device (flag kMoves) that got under way, since the VM was
  // made: what the host's failure rules compare (docs/host.md).
  uint64_t motions() const { return motions_; }
  // Where the invocation is (top frame), for progress and diagnostics.
  uint32_t currentFunction() const { return depth_ ? frames_[depth_ - 1].function : 0; }
  uint32_t currentLine() const;
  uint32_t depth() const { return depth_; }
  const Frame& frame(uint32_t i) const { return frames_[i]; }
  uint16_t runningBuiltin() const { return runningBuiltin_; }
  // Suspended before a command, until the journal holds the state that allows it.
  bool waitingForJournal() const { return waitingForJournal_; }

  // The global transforms (program().globalTrsfNames order). They keep their values between
  // invocations; load() and resetGlobals() set them to their declared values.
  std::span<const Eigen::Isometry3d> globals() const { return {trsfs_.data(), globalCount_}; }
  void setGlobal(uint32_t index, const Eigen::Isometry3d& value) { trsfs_[index] = value; }
  void resetGlobals();

  // Used by CallContext.
  Eigen::Isometry3d& trsfSlot(uint32_t absolute) { return trsfs_[absolute]; }
  const Value& param(const Frame& f, uint32_t i) const { return params_[f.paramBase + i]; }
  const Frame& top() const { return frames_[depth_ - 1]; }
  Host& host() { return host_; }

 private:
  bool matchesBuiltins(const Program& program, ErrorText& why) const;
  RunState fail();
  // Events cost one predictable branch when no one observes.
  void emit(EventKind kind, uint16_t builtin = 0) {
    if (__builtin_expect(observer_ != nullptr, 0)) emitEvent(kind, builtin);
  }
  void emitEvent(EventKind kind, uint16_t builtin);
  bool pushFrame(uint32_t function, const Operand* args, uint8_t argc, const Frame* caller);
  Value argValue(const Operand& op, const Frame& caller, const Function& fn) const;
  uint32_t absoluteTrsf(const Operand& op, const Frame& f) const;
  void unwind(std::string_view why);

  const BuiltinTable& builtins_;
  Host& host_;
  StateGate* gate_;
  Limits limits_;
  std::shared_ptr<const Program> program_;
  std::vector<Frame> frames_;
  std::vector<Value> params_;
  std::vector<Eigen::Isometry3d> trsfs_;
  uint32_t depth_ = 0;
  uint32_t paramTop_ = 0, localTop_ = 0, globalCount_ = 0;
  RunState state_ = RunState::Idle;
  uint64_t executed_ = 0;
  uint64_t motions_ = 0;
  ErrorText error_;
  Observer observer_ = nullptr;
  void* observerUser_ = nullptr;
  // The builtin that is Running while suspended.
  uint16_t runningBuiltin_ = 0;
  bool stepping_ = false;
  bool waitingForJournal_ = false;
  const Operand* runningOps_ = nullptr;
  uint8_t runningArgc_ = 0;
  ActionSlot action_;
};

}  // namespace labseq::vm
