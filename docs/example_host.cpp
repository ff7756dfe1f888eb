// A complete small host program for labseq (docs/embedding.md walks through it).
//
// It binds the standard commands to a toy robot, registers one custom command (`shake`), writes a
// tiny script database into a temporary directory, and then, through labseq::Runtime:
//   1. runs LoadPlate (checkstate only) and ShakePlate (a motion and the custom command),
//   2. shows a refusal (REQUIRES no longer holds),
//   3. sets the state back by an operator override, starts ShakePlate again and aborts it halfway,
//   4. prints the journal.
// Every step is checked; the program exits non-zero if anything is not as documented. It is built
// and run by CTest as `docs_example_host` (test/docs/CMakeLists.txt).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <thread>

#include "builtins/standard.hpp"
#include "runtime/labseq.hpp"

namespace {

using namespace labseq;

int failures = 0;
#define EXPECT(cond)                                                        \
  do {                                                                      \
    if (!(cond)) {                                                          \
      std::fprintf(stderr, "%s:%d: FAILED: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                           \
    }                                                                       \
  } while (0)

// ---------------------------------------------------------------------------------------------
// 1. The robot behind the standard commands (builtins/robot.hpp). A real host forwards these to
//    its arm, platform and camera engines; this one completes every motion after a few ticks and
//    remembers the last target.
class ToyRobot : public builtins::Robot {
 public:
  Eigen::Isometry3d lastTarget = Eigen::Isometry3d::Identity();
  int motions = 0, halts = 0;
  std::string lastMessage;

  ActionStatus armStart(vm::ErrorText&) override { return ActionStatus::Succeeded; }
  ActionStatus armStop(vm::ErrorText&) override { return ActionStatus::Succeeded; }
  ActionStatus beginApproach(const Eigen::Isometry3d& t, vm::ErrorText&) override { return begin(t); }
  ActionStatus beginRetreat(const Eigen::Isometry3d& t, vm::ErrorText&) override { return begin(t); }
  ActionStatus beginMove(const Eigen::Isometry3d& t, bool, vm::ErrorText&) override { return begin(t); }
  ActionStatus beginCircle(const Eigen::Isometry3d&, const Eigen::Isometry3d&, const Eigen::Isometry3d& end, vm::ErrorText&) override {
    return begin(end);
  }
  ActionStatus beginForceMove(const Eigen::Isometry3d& t, const ForceSpec*, const ForceSpec*, vm::ErrorText&) override { return begin(t); }
  ActionStatus beginGripper(bool, vm::ErrorText&) override { return begin(lastTarget); }
  ActionStatus pushSpeed(double, vm::ErrorText&) override { return ActionStatus::Succeeded; }
  ActionStatus popSpeed(vm::ErrorText&) override { return ActionStatus::Succeeded; }
  Eigen::Isometry3d toolPose() const override { return lastTarget; }
  ActionStatus lookForRegion(uint32_t, builtins::Displacement& d, vm::ErrorText&) override { return look(d); }
  ActionStatus lookForModel(uint32_t, builtins::Displacement& d, vm::ErrorText&) override { return look(d); }
  ActionStatus lookForSlot(uint32_t, bool, builtins::Displacement& d, vm::ErrorText&) override { return look(d); }
  double centerTolerance() const override { return 0.5e-3; }
  double centerToleranceAngle() const override { return 0.5 * std::numbers::pi / 180; }
  int centerMaxTries() const override { return 5; }
  ActionStatus beginDriveTo(uint32_t, vm::ErrorText&) override { return begin(lastTarget); }
  ActionStatus beginDriveForward(double, vm::ErrorText&) override { return begin(lastTarget); }
  ActionStatus beginWait(double, vm::ErrorText&) override { return begin(lastTarget); }
  ActionStatus beginReadBarcode(uint32_t, vm::ErrorText&) override { return begin(lastTarget); }
  void message(std::string_view text) override {
    lastMessage = std::string(text);  // a real host shows it to the operator
    std::printf("  message: %s\n", lastMessage.c_str());
  }
  // The one running action: done after three ticks.
  ActionStatus poll(vm::ErrorText&) override { return --ticksLeft_ > 0 ? ActionStatus::Running : ActionStatus::Succeeded; }
  void halt() override { ++halts; ticksLeft_ = 0; }

 private:
  ActionStatus begin(const Eigen::Isometry3d& target) {
    lastTarget = target;
    ++motions;
    ticksLeft_ = 3;
    return ActionStatus::Running;
  }
  static ActionStatus look(builtins::Displacement& d) {
    d = builtins::Displacement{};  // "seen exactly where expected"
    return ActionStatus::Succeeded;
  }
  int ticksLeft_ = 0;
};

// ---------------------------------------------------------------------------------------------
// 2. A custom command:  shake <device> <time>  (e.g. `shake at 2s`).
//    The engine it drives is its `self`; per-invocation data lives in the ActionSlot.
struct Shaker {
  double tick = 0.5;  // seconds per control period of this toy
  int starts = 0, ticks = 0, halts = 0;
  uint32_t lastDevice = 0;
  double shakenSeconds = 0;
};
struct ShakeRun {
  double remaining;
};

ActionStatus shakeStart(const vm::CallContext& c, vm::ActionSlot& slot) {
  auto& shaker = c.self<Shaker>();
  double seconds = c.number(1);  // SI: the compiler already converted 2s / 2000ms
  if (seconds <= 0) {
    c.error().format("shake: the time must be positive, got %g s", seconds);
    return ActionStatus::Failed;  // refused in start(): nothing moved
  }
  ++shaker.starts;
  shaker.lastDevice = c.device(0);
  slot.as<ShakeRun>().remaining = seconds;
  return ActionStatus::Running;  // the VM suspends; the host's loop calls resume() once per tick
}

ActionStatus shakeRunning(const vm::CallContext& c, vm::ActionSlot& slot) {
  auto& shaker = c.self<Shaker>();
  auto& run = slot.as<ShakeRun>();
  ++shaker.ticks;
  shaker.shakenSeconds += shaker.tick;
  run.remaining -= shaker.tick;
  return run.remaining > 1e-9 ? ActionStatus::Running : ActionStatus::Succeeded;
}

void shakeHalted(const vm::CallContext& c, vm::ActionSlot&) { ++c.self<Shaker>().halts; }  // stop the motor

void registerShake(vm::BuiltinTable& table, Shaker& shaker) {
  vm::Builtin b;
  b.signature = vm::Signature{"shake",
                              {vm::ParamSpec{vm::ArgKind::Device, "device", false, {}},
                               vm::ParamSpec{vm::ArgKind::Time, "time", false, {}}},
                              vm::kMoves,
                              "shake the plate standing on the device for a time"};
  b.start = shakeStart;
  b.running = shakeRunning;
  b.halted = shakeHalted;
  b.self = &shaker;
  table.add(std::move(b));
}

// ---------------------------------------------------------------------------------------------
// 3. The Host: where a device is now. A real host composes the device's nominal frame with the
//    deviation the platform reported at the device's station.
class LabHost : public vm::Host {
 public:
  Runtime* runtime = nullptr;
  Eigen::Isometry3d deviceFrame(uint32_t device) override { return runtime->program()->devices[device].frame; }
};

// 4. Observing events (called synchronously from the VM; must not block).
struct Trace {
  Runtime* runtime = nullptr;
  int builtinStarts = 0, calls = 0, aborted = 0;
};
void observe(void* user, const vm::Event& e) {
  auto& t = *static_cast<Trace*>(user);
  const vm::Program& p = *t.runtime->program();
  switch (e.kind) {
    case vm::EventKind::CallEnter: ++t.calls; break;
    case vm::EventKind::BuiltinStart:
      ++t.builtinStarts;
      std::printf("  %s:%u  %s\n", p.functions[e.function]->name.c_str(), e.line, p.builtinNames[e.builtin].c_str());
      break;
    case vm::EventKind::Aborted: ++t.aborted; break;
    default: break;
  }
}

const char* kScript = R"(# written by docs/example_host.cpp
attribute plate in {none, onshaker, shaken} = none

device shaker
  station 1.20m 2.00m 90deg
  base 600mm 0 100mm 180deg 0 0
  frame plate 0 40mm 0 0 0 0
end

trsf above = 0 0 -50mm 0 0 0

function LoadPlate
  checkstate REQUIRES plate=none CHANGES plate=onshaker
  message "put the plate on the shaker"
end

function ShakePlate(at: device, t: time)
  checkstate REQUIRES plate=onshaker CHANGES plate=shaken
  move at.plate * above
  shake at t
end
)";

// Runs the started invocation to its end: one resume() per tick while a builtin is Running.
vm::RunState runToEnd(Runtime& rt, int maxTicks = 1000) {
  vm::RunState s = rt.run();
  while (s == vm::RunState::Suspended && maxTicks-- > 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // the next tick
    s = rt.resume();
  }
  return s;
}

std::string valueOf(Runtime& rt, const char* attribute) {
  auto& sm = rt.stateMachine();
  auto a = sm.schema().findAttribute(attribute);
  return a ? std::string(sm.schema().valueName(*a, sm.value(*a))) : "?";
}

}  // namespace

int main() {
  // The script database: a directory of .seq files.
  char tmpl[] = "/tmp/labseq_example_XXXXXX";
  if (!::mkdtemp(tmpl)) return 2;
  const std::filesystem::path dir = tmpl;
  std::ofstream(dir / "lab.seq") << kScript;

  ToyRobot robot;
  Shaker shaker;
  LabHost host;
  std::string error;
  Runtime::Options options;
  options.roots = {dir.string()};
  options.journal = dir / "lab.journal";
  options.createJournal = true;  // a new lab; a real host opens its existing journal (labseq state init makes one)
  // The host registers the standard commands (move, open, close, message, ...) over the robot;
  // a program adds its own devices' commands here.
  options.moreCommands = [&shaker](vm::BuiltinTable& table) { registerShake(table, shaker); };
  auto rt = Runtime::open(options, robot, host, error);
  if (!rt) {
    std::fprintf(stderr, "open: %s\n", error.c_str());
    return 1;
  }
  host.runtime = rt.get();
  Trace trace{rt.get()};
  rt->setObserver(observe, &trace);

  // 1. Two invocations that succeed.
  std::printf("LoadPlate\n");
  EXPECT(!rt->start("LoadPlate"));  // nullopt: started
  EXPECT(runToEnd(*rt) == vm::RunState::Finished);
  EXPECT(robot.lastMessage == "put the plate on the shaker");
  EXPECT(valueOf(*rt, "plate") == "onshaker");

  std::printf("ShakePlate shaker 2s\n");
  EXPECT(!rt->start("ShakePlate", {"shaker", "2s"}));
  EXPECT(runToEnd(*rt) == vm::RunState::Finished);
  EXPECT(shaker.starts == 1);
  EXPECT(shaker.ticks == 4);  // 2 s at 0.5 s a tick
  EXPECT(std::abs(shaker.shakenSeconds - 2.0) < 1e-9);
  EXPECT(shaker.lastDevice == static_cast<uint32_t>(rt->program()->findDevice("shaker")));
  // move at.plate * above = base * plate * above. The base frame is turned 180 deg about x (z points
  // down into the device), so plate's +40 mm y is -40 mm and above's -50 mm z is +50 mm in the arm's frame.
  EXPECT((robot.lastTarget.translation() - Eigen::Vector3d(0.600, -0.040, 0.150)).norm() < 1e-9);
  EXPECT(valueOf(*rt, "plate") == "shaken");

  // 2. Refused: the REQUIRES plate=onshaker does not hold any more. Nothing moves.
  int motionsBefore = robot.motions;
  EXPECT(!rt->start("ShakePlate", {"shaker", "2s"}));
  EXPECT(runToEnd(*rt) == vm::RunState::Failed);
  std::printf("refused: %s\n", rt->outcome().message.c_str());
  EXPECT(rt->outcome().failure == Failure::StateRefused);
  EXPECT(rt->outcome().message.find("requires plate=onshaker, but plate is shaken") != std::string::npos);
  EXPECT(robot.motions == motionsBefore);
  EXPECT(valueOf(*rt, "plate") == "shaken");  // a refusal before anything moved changes nothing

  // A bad argument is refused by start() itself, before the VM runs.
  auto bad = rt->start("ShakePlate", {"shaker", "2"});
  EXPECT(bad && bad->reason == Refused::BadArguments);
  if (bad) std::printf("bad argument: %s\n", bad->message.c_str());

  // 3. The operator puts the plate back (journaled with a reason), then aborts a long shake halfway.
  EXPECT(rt->setAttribute("plate", "onshaker", "plate put back by hand", "example").ok());
  EXPECT(!rt->start("ShakePlate", {"shaker", "10s"}));
  vm::RunState s = rt->run();
  // Five ticks of shaking (the shake starts once the journal holds the checkstate before it).
  for (int i = 0; i < 1000 && s == vm::RunState::Suspended && shaker.ticks < 5; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    s = rt->resume();
  }
  EXPECT(s == vm::RunState::Suspended);
  EXPECT(rt->vm().runningBuiltin() == rt->builtins().indexOf("shake"));
  rt->abort("operator pressed stop");
  EXPECT(runToEnd(*rt) == vm::RunState::Aborted);  // reported once the journal holds it
  EXPECT(shaker.halts == 1);                   // the running builtin was halted
  EXPECT(valueOf(*rt, "plate") == "unknown");  // its CHANGES are unknown until an operator sets them
  EXPECT(trace.aborted == 1);
  EXPECT(trace.builtinStarts >= 5);

  // 4. The journal: every invocation, change, override and refusal, durably.
  auto history = rt->stateMachine().history(state::HistoryFilter{});
  EXPECT(history.ok());
  int ends = 0;
  if (history) {
    std::printf("journal\n");
    for (const auto& r : *history) {
      std::printf("  %s\n", state::formatRecord(r).c_str());
      ends += r.kind == state::RecordKind::End;
    }
  }
  EXPECT(ends == 4);  // success, success, refused, aborted

  rt.reset();
  std::filesystem::remove_all(dir);
  if (failures) std::fprintf(stderr, "%d check(s) failed\n", failures);
  else std::printf("all checks passed\n");
  return failures ? 1 : 0;
}
