#pragma once
// The one host (docs/host.md): the script database, the checker, the VM, the state gate, the
// journal and the robot, with the one policy that every front end shares. `labseq dryrun`, the
// REPL, `labseq serve` and an embedding program are thin front ends over a Runtime:
//
//   labseq::Runtime::Options options{{"scripts", "stdlib"}, "lab.journal"};
//   auto rt = labseq::Runtime::open(options, robot, robot /* device frames */, why);
//   if (auto refused = rt->start({"SampleManagement"})) { ...refused->message... }
//   while (rt->run() == vm::RunState::Suspended) { /* a tick passes */ rt->resume(); }
//   rt->outcome();   // how it ended: typed, with what became unknown and what a sensor re-established
//
// The policy, in one place:
//   - every check runs against the live state, reasonability attributes included;
//   - over the process-control interface only functions the checker vouches for run (a checkstate,
//     or a sequence of such); typed lines and unguarded functions are operator actions, journaled
//     with who;
//   - after a failure only what may have changed becomes unknown, and the robot's sensors
//     re-establish what they can; a refusal before anything moved changes nothing;
//   - what the robot measured (global transforms set by the scripts) stays valid across
//     invocations until the platform drives, and is journaled;
//   - the speed stack and every other per-invocation state unwind when an invocation ends;
//   - messages and emergency stops are journaled.
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "builtins/robot.hpp"
#include "runtime/database.hpp"
#include "runtime/guarded_robot.hpp"
#include "runtime/journaled_gate.hpp"
#include "runtime/state/state_machine.hpp"
#include "runtime/vm/vm.hpp"
#include "devices/common/spsc_ring.hpp"

namespace labseq {

// Who asks for an invocation: the process-control system may only run what the checker vouches
// for; an operator (the REPL, or a server client that says so) may run anything, journaled.
enum class Caller : uint8_t { ProcessControl, Operator };

struct RunRequest {
  std::string function;            // the function to invoke (empty when `lines` are run)
  std::vector<std::string> args;   // its arguments as text ("pipette", "35mm")
  std::string lines;               // an operator's script lines, run as one function
  Caller caller = Caller::ProcessControl;
  std::string who = "process control";
  double speed = 1;                // lines only: run them under `pushspeed speed`
};

// Why start() refused; nothing has moved and the state is unchanged.
enum class Refused : uint8_t { Busy, NoSuchFunction, BadArguments, CheckFailed, SchemaChanged, OperatorOnly, NoLines, Journal };
const char* refusedName(Refused r);

struct Refusal {
  Refused reason;
  std::string message;
};

// How an invocation ended.
enum class Failure : uint8_t { None, StateRefused, DeviceFault, ScriptFailed, Aborted, Journal };
const char* failureName(Failure f);

struct AttributeFailure {
  std::string attribute, value, required;  // value "unknown" when it is
};

struct Outcome {
  vm::RunState state = vm::RunState::Idle;
  Failure failure = Failure::None;
  std::string message;
  std::string function, file;   // where it failed
  uint32_t line = 0;
  std::string where;            // the call chain, "SampleManagement:7 > HoldTubeSampler (file:4)"
  std::string command;          // the command that failed, if one did
  std::string device;           // what it drove: arm, platform, camera, script
  std::vector<AttributeFailure> refusal;  // StateRefused: every failing term
  std::vector<std::string> unknown;       // attributes that became unknown
  std::vector<std::string> reestablished; // "gripper=empty (the gripper is empty)"
  bool moved = false;                     // the arm or gripper moved during the invocation
};

// Which attributes the robot's sensors can re-establish (docs/host.md), by name; an attribute the
// scripts do not declare is not used.
struct SensorRules {
  std::string gripper = "gripper";   // its value names what the gripper holds...
  std::string gripperEmpty = "empty";  // ...or this when it is empty
  std::string holding = "holding";   // `charger` when docked at the charger, `parked` when the arm is parked elsewhere
  std::string holdingCharger = "charger";
  std::string holdingParked = "false";
};

class Runtime {
 public:
  // The journal's sample records of the robot's inventory (sample tracking).
  static constexpr const char* kInventoryKey = "inventory";

  struct Options {
    std::vector<std::string> roots;        // script database: directories and files
    std::filesystem::path journal;         // the durable state journal (SQLite); must exist unless createJournal
    bool createJournal = false;            // make a new journal there (refused if one exists: labseq state init)
    vm::Limits limits{};
    bool keepLastGood = false;             // run the last good version when an edit breaks the check
    ChangeDetection changes = ChangeDetection::Watch;
    std::filesystem::path scratchDir;      // where operator lines are written; empty: no lines
    SensorRules sensors{};
    // More commands after the standard ones (a host's own devices): called once at open.
    std::function<void(vm::BuiltinTable&)> moreCommands;
  };

  // Registers the standard commands over `robot`, reads and checks the scripts, binds the robot to
  // them, opens the journal and restores what the robot measured. Null with `why`.
  static std::unique_ptr<Runtime> open(Options options, builtins::Robot& robot, vm::Host& frames, std::string& why);
  ~Runtime();

  // Re-reads what changed, checks, applies the caller policy, parses the arguments and starts
  // the function (nothing has moved yet). nullopt when started.
  std::optional<Refusal> start(const RunRequest& request);
  // The same for a function invoked as the process-control system would.
  std::optional<Refusal> start(std::string function, std::vector<std::string> args = {}) {
    RunRequest r;
    r.function = std::move(function);
    r.args = std::move(args);
    return start(r);
  }
  vm::RunState run();
  vm::RunState resume();
  void abort(std::string_view reason, std::string_view who = "operator");
  // Halts the robot at once (aborting what runs) and journals who and why.
  void emergencyStop(std::string_view reason, std::string_view who);
  // Suspended until the invocation has ended and the journal holds how (the journal is written on
  // its own thread: an end is reported only once it is durable).
  vm::RunState state() const { return settling_ ? vm::RunState::Suspended : vmRunning() ? vm_.state() : ended_; }
  bool running() const { return settling_ || vmRunning(); }
  // The invocation has ended; its journal records are being written.
  bool settling() const { return settling_; }
  // For a loop that need not keep a tick (the dry run on simulated time): blocks while a motion or
  // the end waits for the journal, instead of resuming in a spin. Returns at once otherwise.
  void awaitJournal() {
    if (settling_ || vm_.waitingForJournal()) (void)machine_->waitFlushed();
  }
  const Outcome& outcome() const { return outcome_; }  // of the last invocation that ended
  const RunRequest& request() const { return request_; }  // of the current or last invocation
  int64_t execution() const { return execution_; }     // its journal id

  // An operator sets an attribute (value "unknown" allowed), journaled with who and why.
  Result<> setAttribute(std::string_view attribute, std::string_view value, std::string_view reason, std::string_view who);
  // "holding=charger gripper=empty ..."
  std::string describeState() const;
  // What the robot measured and still holds valid: (transform name, pose).
  std::vector<std::pair<std::string, Eigen::Isometry3d>> measured() const;
  // Functions the process-control interface may invoke (a checkstate, or a sequence of such).
  bool vouched(uint32_t function) const;

  // What the operator must be told at once: the scripts' messages and the robot's notices (an
  // obstacle), journaled already. Each front end shows them (the server as a notification).
  struct Told {
    builtins::Notice notice;
    bool fromScript = false;  // a `message` command; else the robot's notice
  };
  bool nextTold(Told& out) { return told_.pop(out); }

  void setObserver(vm::Observer observer, void* user) {
    observer_ = observer;
    observerUser_ = user;
  }
  const lang::Diagnostics& diagnostics() const { return db_.diagnostics(); }
  Database& database() { return db_; }
  const vm::BuiltinTable& builtins() const { return builtins_; }
  vm::Vm& vm() { return vm_; }
  state::StateMachine& stateMachine() { return *machine_; }
  const vm::Program* program() const { return loaded_.get(); }
  GuardedRobot& robot() { return robot_; }

 private:
  Runtime(Options options, builtins::Robot& robot, vm::Host& frames);
  static void observe(void* self, const vm::Event& e);
  static void onDrive(void* self);
  static bool where(void* self, uint32_t& function, uint32_t& line);
  void forward(const vm::Event& e) {
    if (observer_) observer_(observerUser_, e);
  }
  bool vmRunning() const { return vm_.state() == vm::RunState::Suspended || vm_.state() == vm::RunState::Ready; }
  vm::RunState after(vm::RunState st);
  vm::RunState settle();
  std::optional<Refusal> load(bool forLines = false);
  Result<> writeLines(const RunRequest& request);
  void clearLines();
  bool onlyLinesFail() const;
  void finish(vm::RunState st);
  void markUnknown(std::vector<state::AttrIndex> attributes, const std::string& why);
  void reestablish();
  std::vector<state::AttrIndex> sensedAttributes() const;
  void journalNotices();
  void journalInventory();
  void journalMeasured();
  void restoreMeasured();
  void computeArmAttributes();

  Options options_;
  GuardedRobot robot_;
  vm::BuiltinTable builtins_;
  Database db_;
  std::unique_ptr<state::StateMachine> machine_;
  std::unique_ptr<JournaledGate> gate_;
  vm::Vm vm_;
  std::shared_ptr<const vm::Program> loaded_;
  std::vector<uint8_t> vouched_;          // per function of loaded_
  std::vector<state::AttrIndex> armAttributes_;  // what an arm or gripper motion may change
  RunRequest request_;
  Outcome outcome_;
  int64_t execution_ = 0;
  uint64_t motionsAtStart_ = 0;
  bool suspendedOnLast_ = false;         // the VM suspended on the last command started: it got under way
  std::string lastMeasured_ = "{}";       // the measured transforms as last journaled (JSON)
  std::vector<state::Value> valuesAtStart_;
  std::chrono::steady_clock::time_point startedAt_{};
  bool drove_ = false;
  uint64_t journaledInventory_ = 0;       // the robot's inventory revision last journaled
  bool settling_ = false;                 // ended; the journal is still writing how
  vm::RunState ended_ = vm::RunState::Idle;  // how the last invocation ended, once settled
  std::string failFunction_, failFile_, failWhere_;
  uint32_t failLine_ = 0;
  uint16_t lastBuiltin_ = UINT16_MAX;
  bool builtinOpen_ = false, justEnded_ = false, failedInCommand_ = false;
  vm::Observer observer_ = nullptr;
  void* observerUser_ = nullptr;
  SpscRing<Told, 64> told_;
};

}  // namespace labseq
