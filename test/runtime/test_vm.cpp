// The VM over scripts compiled by the script database with test builtins.
#include "test/runtime/vm_fixture.hpp"

using namespace labseq;
using namespace labseq::test;
using vm::RunState;
using vm::Value;

namespace {

struct World {
  TestHost host;
  TestGate gate;
  vm::Limits limits;
  std::shared_ptr<const vm::Program> program;
  std::unique_ptr<vm::Vm> machine;
  explicit World(const std::string& text, vm::Limits l = {}) : limits(l) {
    rec.reset();
    program = compile(text);
    machine = std::make_unique<vm::Vm>(testTable(), host, &gate, limits);
    vm::ErrorText why;
    REQUIRE(machine->load(program, why));
  }
  RunState invoke(const char* name, std::initializer_list<Value> args = {}) {
    std::vector<Value> v(args);
    REQUIRE(machine->invoke(fn(*program, name), v));
    return machine->run();
  }
};

const char* kDecls =
    "attribute holding in {a, b, c} = a\n"
    "attribute gripper in {empty, full} = empty\n"
    "trsf t = 0 0 0 0 0 0\n"
    "trsf small = 0 0 1mm 0 0 0\n"
    "trsf big = 0 0 10mm 0 0 0\n"
    "trsf rotd = 0 0 0 0 0 10deg\n"
    "trsf a = 1m 0 0 0 0 90deg\n"
    "device dev0\nend\n"
    "device dev1\n  frame top 0 0 100mm 0 0 0\nend\n";

}  // namespace

TEST_CASE("straight-line builtin calls") {
  World w(std::string(kDecls) + "function F\n  noop\n  noop\n  noop\nend\n");
  CHECK(w.invoke("F") == RunState::Finished);
  CHECK(rec.noop == 3);
  CHECK(w.machine->instructionsExecuted() == 4);  // three builtins and the return
  CHECK(w.machine->error().empty());
  // Invoking again runs again from the start.
  CHECK(w.invoke("F") == RunState::Finished);
  CHECK(rec.noop == 6);
}

TEST_CASE("call with parameters: length and device by value, trsf by reference") {
  World w(std::string(kDecls) +
          "function Set(x: trsf, d: length, at: device)\n  setz x d\n  dev at\n  num d\nend\n"
          "function F\n  call Set t 35mm dev1\n  gett t\n  newtrsf loc 0 0 0 0 0 0\n  call Set loc 10mm dev0\n  gett loc\n  gett t\nend\n");
  CHECK(w.invoke("F") == RunState::Finished);
  REQUIRE(rec.trsfCount == 3);
  CHECK(rec.trsfs[0].translation().z() == doctest::Approx(0.035));
  CHECK(rec.trsfs[1].translation().z() == doctest::Approx(0.010));
  CHECK(rec.trsfs[2].translation().z() == doctest::Approx(0.035));  // the local did not alias the global
  REQUIRE(rec.deviceCount == 2);
  CHECK(rec.devices[0] == 1);
  CHECK(rec.devices[1] == 0);
  REQUIRE(rec.numberCount == 2);
  CHECK(rec.numbers[0] == doctest::Approx(0.035));
  CHECK(rec.numbers[1] == doctest::Approx(0.010));
}

TEST_CASE("host arguments bind to the parameters of the invoked function") {
  World w(std::string(kDecls) + "function Set(x: trsf, d: length, at: device)\n  setz x d\n  dev at\n  gett x\nend\n");
  uint32_t tIndex = 0;  // global transform slot of t
  for (std::size_t i = 0; i < w.program->globalTrsfNames.size(); ++i)
    if (w.program->globalTrsfNames[i] == "t") tIndex = static_cast<uint32_t>(i);
  CHECK(w.invoke("Set", {Value{0, tIndex}, Value{0.25, 0}, Value{0, 1}}) == RunState::Finished);
  REQUIRE(rec.trsfCount == 1);
  CHECK(rec.trsfs[0].translation().z() == doctest::Approx(0.25));
  CHECK(rec.devices[0] == 1);
  // Wrong argument count: refused.
  std::vector<Value> none;
  CHECK_FALSE(w.machine->invoke(fn(*w.program, "Set"), none));
}

TEST_CASE("global transforms keep what an invocation set until the host resets them") {
  World w(std::string(kDecls) + "function Set(x: trsf, d: length)\n  setz x d\nend\n"
                                "function F\n  gett t\n  call Set t 5mm\n  gett t\nend\n");
  CHECK(w.invoke("F") == RunState::Finished);
  CHECK(w.invoke("F") == RunState::Finished);  // a Hold and its Take as two invocations
  w.machine->resetGlobals();                    // the host: the platform drove, the measurement lapsed
  CHECK(w.invoke("F") == RunState::Finished);
  REQUIRE(rec.trsfCount == 6);
  CHECK(rec.trsfs[0].translation().z() == 0);
  CHECK(rec.trsfs[1].translation().z() == doctest::Approx(0.005));
  CHECK(rec.trsfs[2].translation().z() == doctest::Approx(0.005));
  CHECK(rec.trsfs[4].translation().z() == 0);
}

TEST_CASE("callif takes both outcomes, on TRANS and ROT, with every comparison") {
  World w(std::string(kDecls) +
          "function Hit\n  noop\nend\n"
          "function F\n"
          "  callif TRANS small < 5mm Hit\n"   // taken
          "  callif TRANS big < 5mm Hit\n"     // not
          "  callif TRANS big >= 10mm Hit\n"   // taken (equal)
          "  callif TRANS big > 10mm Hit\n"    // not
          "  callif ROT rotd > 5deg Hit\n"     // taken
          "  callif ROT rotd <= 5deg Hit\n"    // not
          "end\n");
  CHECK(w.invoke("F") == RunState::Finished);
  CHECK(rec.noop == 3);
}

TEST_CASE("callif with a parameter limit, a parameter transform and arguments") {
  World w(std::string(kDecls) + "function Hit(d: length)\n  num d\nend\n"
                                "function P(x: trsf, lim: length)\n  callif TRANS x < lim Hit 7mm\nend\n"
                                "function F\n  call P small 2mm\n  call P small 0.5mm\n  call P big 11mm\nend\n");
  CHECK(w.invoke("F") == RunState::Finished);
  REQUIRE(rec.numberCount == 2);
  CHECK(rec.numbers[0] == doctest::Approx(0.007));
}

TEST_CASE("settrsf, newtrsf and multtrsf values") {
  World w(std::string(kDecls) + "function F\n  newtrsf n 0 2m 0 0 0 0\n  settrsf t a\n  multtrsf t n\n  gett t\n"
                                "  settrsf t 0 0 3mm 0 0 0\n  gett t\n  gett n\n  gett a\nend\n");
  CHECK(w.invoke("F") == RunState::Finished);
  REQUIRE(rec.trsfCount == 4);
  // t = a * n: a turns 90 deg about Z and sits at x = 1 m; n is 2 m along Y.
  CHECK(rec.trsfs[0].translation().x() == doctest::Approx(-1.0));
  CHECK(std::abs(rec.trsfs[0].translation().y()) < 1e-12);
  CHECK(Eigen::AngleAxisd(rec.trsfs[0].linear()).angle() == doctest::Approx(M_PI / 2));
  CHECK(rec.trsfs[1].translation().z() == doctest::Approx(0.003));
  CHECK(rec.trsfs[1].linear().isIdentity(1e-12));
  CHECK(rec.trsfs[2].translation().y() == doctest::Approx(2.0));
  CHECK(rec.trsfs[3].translation().x() == doctest::Approx(1.0));  // a is unchanged
}

TEST_CASE("position equations: device, device.frame, inv and transforms") {
  World w(std::string(kDecls) + "function F\n  pose dev1 * dev1.top * small\n  pose inv(dev1) * big\nend\n");
  CHECK(w.invoke("F") == RunState::Finished);
  REQUIRE(rec.trsfCount == 2);
  // dev1 is at x = 1 m (host); its frame top is 100 mm up; dev1 * dev1.top composes the device twice.
  CHECK(rec.trsfs[0].translation().x() == doctest::Approx(2.0));
  CHECK(rec.trsfs[0].translation().z() == doctest::Approx(0.101));
  CHECK(rec.trsfs[1].translation().x() == doctest::Approx(-1.0));
  CHECK(rec.trsfs[1].translation().z() == doctest::Approx(0.010));
}

TEST_CASE("suspension while a builtin runs, and resume") {
  World w(std::string(kDecls) + "function F\n  noop\n  poll 3\n  noop\nend\n");
  CHECK(w.invoke("F") == RunState::Suspended);
  CHECK(rec.noop == 1);
  CHECK(rec.starts == 1);
  CHECK(w.machine->state() == RunState::Suspended);
  CHECK(testTable().at(w.machine->runningBuiltin()).signature.name == "poll");
  CHECK(w.machine->currentLine() == 15);  // kDecls has 12 lines
  CHECK(w.machine->resume() == RunState::Suspended);
  CHECK(w.machine->resume() == RunState::Suspended);
  CHECK(rec.noop == 1);
  CHECK(w.machine->resume() == RunState::Finished);
  CHECK(rec.polls == 3);
  CHECK(rec.noop == 2);
  CHECK(rec.halted == 0);
  // resume when finished changes nothing.
  CHECK(w.machine->resume() == RunState::Finished);
}

TEST_CASE("a rule is completed when its function returns") {
  World w(std::string(kDecls) + "function F\n  checkstate REQUIRES holding=a CHANGES holding=b, gripper=full\n  noop\nend\n");
  CHECK(w.invoke("F") == RunState::Finished);
  CHECK(w.gate.requires_ == 1);
  CHECK(w.gate.completes == 1);
  CHECK(w.gate.interrupts == 0);
  CHECK(w.gate.state[0] == 1);
  CHECK(w.gate.state[1] == 1);
}

TEST_CASE("refusal at CHECKSTATE: nothing runs, nothing is marked") {
  World w(std::string(kDecls) + "function F\n  checkstate REQUIRES holding=b CHANGES holding=c\n  noop\nend\n");
  CHECK(w.invoke("F") == RunState::Failed);
  CHECK(rec.noop == 0);
  CHECK(std::string(w.machine->error()) == "attribute 0 is 0, required 1");
  CHECK(w.gate.completes == 0);
  CHECK(w.gate.interrupts == 0);
  CHECK(w.gate.state[0] == 0);
}

TEST_CASE("refusal of a nested call's CHECKSTATE interrupts the caller's active rule") {
  World w(std::string(kDecls) + "function Inner\n  checkstate REQUIRES gripper=full CHANGES gripper=empty\n  noop\nend\n"
                                "function F\n  checkstate REQUIRES holding=a CHANGES holding=b\n  call Inner\nend\n");
  CHECK(w.invoke("F") == RunState::Failed);
  CHECK(rec.noop == 0);
  CHECK(w.gate.interrupts == 1);
  CHECK(w.gate.lastInterrupted == fn(*w.program, "F"));
  CHECK(w.gate.state[0] == TestGate::kUnknown);
}

TEST_CASE("abort at a Running builtin calls halted and marks the active rules interrupted") {
  World w(std::string(kDecls) + "function Inner\n  checkstate REQUIRES gripper=empty CHANGES gripper=full\n  poll 100\nend\n"
                                "function F\n  checkstate REQUIRES holding=a CHANGES holding=b\n  call Inner\n  noop\nend\n");
  CHECK(w.invoke("F") == RunState::Suspended);
  CHECK(w.machine->depth() == 2);
  CHECK(w.machine->resume() == RunState::Suspended);
  w.machine->abort("operator stop");
  CHECK(w.machine->state() == RunState::Aborted);
  CHECK(rec.halted == 1);
  CHECK(rec.noop == 0);
  CHECK(w.gate.completes == 0);
  CHECK(w.gate.interrupts == 2);
  CHECK(std::string(w.gate.why) == "operator stop");
  CHECK(std::string(w.machine->error()) == "operator stop");
  CHECK(w.gate.state[0] == TestGate::kUnknown);
  CHECK(w.gate.state[1] == TestGate::kUnknown);
  // After an abort, resume does nothing and a new invocation is possible.
  CHECK(w.machine->resume() == RunState::Aborted);
  w.gate.state[0] = 0;
  w.gate.state[1] = 0;
  CHECK(w.invoke("F") == RunState::Suspended);
}

TEST_CASE("a builtin that fails after the checkstate marks the rule interrupted") {
  World w(std::string(kDecls) + "function F\n  checkstate REQUIRES holding=a CHANGES holding=b\n  noop\n  failing\n  noop\nend\n");
  CHECK(w.invoke("F") == RunState::Failed);
  CHECK(rec.noop == 1);
  CHECK(std::string(w.machine->error()) == "failing at line 16");
  CHECK(w.gate.interrupts == 1);
  CHECK(std::string(w.gate.why) == "failing at line 16");
  CHECK(w.gate.completes == 0);
}

TEST_CASE("a motion waits until the gate's journal holds the state before it; the others do not ask") {
  World w(std::string(kDecls) + "function F\n  checkstate REQUIRES holding=a CHANGES holding=b\n  noop\n  poll 1\n  noop\nend\n");
  w.gate.durability = vm::Durability::Pending;
  CHECK(w.invoke("F") == RunState::Suspended);
  CHECK(rec.noop == 1);    // not a motion: ran
  CHECK(rec.starts == 0);  // the motion waits
  CHECK(w.machine->waitingForJournal());
  CHECK(w.gate.durableAsked == 1);
  CHECK(w.machine->resume() == RunState::Suspended);  // still pending: asked again, still not started
  CHECK(rec.starts == 0);
  CHECK(w.gate.durableAsked == 2);
  w.gate.durability = vm::Durability::Durable;
  CHECK(w.machine->resume() == RunState::Suspended);  // started: `poll 1` runs for one poll
  CHECK(!w.machine->waitingForJournal());
  CHECK(rec.starts == 1);
  CHECK(w.machine->resume() == RunState::Finished);
  CHECK(rec.noop == 2);
  CHECK(w.gate.durableAsked == 3);
  CHECK(w.gate.completes == 1);
}

TEST_CASE("a journal that failed fails the invocation before the motion; an abort while waiting halts nothing") {
  World w(std::string(kDecls) + "function F\n  checkstate REQUIRES holding=a CHANGES holding=b\n  poll 5\nend\n");
  w.gate.durability = vm::Durability::Failed;
  CHECK(w.invoke("F") == RunState::Failed);
  CHECK(rec.starts == 0);
  CHECK(std::string(w.machine->error()) == "the journal cannot be written: disk full");
  CHECK(w.gate.interrupts == 1);

  w.gate.state[0] = 0;
  w.gate.durability = vm::Durability::Pending;
  CHECK(w.invoke("F") == RunState::Suspended);
  w.machine->abort("operator stop");
  CHECK(w.machine->state() == RunState::Aborted);
  CHECK(rec.starts == 0);
  CHECK(rec.halted == 0);  // nothing was under way
  CHECK(!w.machine->waitingForJournal());
  CHECK(w.gate.interrupts == 2);
}

TEST_CASE("refused operations while an invocation is active") {
  World w(std::string(kDecls) + "function F\n  poll 5\nend\n");
  CHECK(w.invoke("F") == RunState::Suspended);
  std::vector<Value> none;
  CHECK_FALSE(w.machine->invoke(fn(*w.program, "F"), none));
  vm::ErrorText why;
  CHECK_FALSE(w.machine->load(w.program, why));
  CHECK(std::string(why.view()) == "cannot load a program while a function is running");
  CHECK_FALSE(w.machine->invoke(9999, none));
  w.machine->abort("done");
  CHECK(w.machine->load(w.program, why));
}

TEST_CASE("call depth limit") {
  std::string s = kDecls;
  for (int i = 1; i <= 5; ++i) s += "function F" + std::to_string(i) + "\n" + (i < 5 ? "  call F" + std::to_string(i + 1) + "\n" : "  noop\n") + "end\n";
  World w(s, vm::Limits{4, 1000});
  CHECK(w.invoke("F1") == RunState::Failed);
  CHECK(std::string(w.machine->error()) == "call depth limit of 4 reached calling 'F5'");
  CHECK(rec.noop == 0);
  CHECK(w.invoke("F2") == RunState::Finished);  // four deep is fine
  CHECK(rec.noop == 1);
}

TEST_CASE("instruction budget stops a runaway call tree") {
  // Ten levels of ten calls each: 10^10 builtin calls without a budget.
  std::string s = kDecls;
  s += "function L0\n  noop\nend\n";
  for (int level = 1; level <= 10; ++level) {
    s += "function L" + std::to_string(level) + "\n";
    for (int i = 0; i < 10; ++i) s += "  call L" + std::to_string(level - 1) + "\n";
    s += "end\n";
  }
  World w(s, vm::Limits{32, 100000});
  CHECK(w.invoke("L10") == RunState::Failed);
  CHECK(std::string(w.machine->error()) == "runaway: more than 100000 instructions in one invocation");
  CHECK(w.machine->instructionsExecuted() == 100001);
  int before = rec.noop;
  CHECK(w.invoke("L2") == RunState::Finished);
  CHECK(rec.noop - before == 100);
}

namespace {
struct EventLog {
  int counts[8] = {};
  int n = 0;
};
void observe(void* user, const vm::Event& e) {
  auto* log = static_cast<EventLog*>(user);
  ++log->counts[static_cast<int>(e.kind)];
  ++log->n;
}
}  // namespace

TEST_CASE("the observer sees the invocation's events") {
  World w(std::string(kDecls) + "function G\n  noop\nend\nfunction F\n  call G\n  poll 1\nend\n");
  EventLog log;
  w.machine->setObserver(observe, &log);
  CHECK(w.invoke("F") == RunState::Suspended);
  CHECK(w.machine->resume() == RunState::Finished);
  using K = vm::EventKind;
  CHECK(log.counts[int(K::Started)] == 1);
  CHECK(log.counts[int(K::CallEnter)] == 1);
  CHECK(log.counts[int(K::CallReturn)] == 2);
  CHECK(log.counts[int(K::BuiltinStart)] == 2);
  CHECK(log.counts[int(K::BuiltinEnd)] == 2);
  CHECK(log.counts[int(K::Finished)] == 1);
}

// A copy of the test table with one entry changed by `edit` (index, new signature).
static vm::BuiltinTable alteredTable(std::size_t index, const vm::Signature& replacement, bool dropLast = false) {
  vm::BuiltinTable t;
  const auto& all = testTable().all();
  for (std::size_t i = 0; i < all.size() - (dropLast ? 1 : 0); ++i) {
    vm::Builtin b = all[i];
    if (i == index) b.signature = replacement;
    t.add(std::move(b));
  }
  return t;
}

TEST_CASE("load refuses a program compiled against another builtin table, naming the first mismatch") {
  const auto program = compile("function F\n  num 5mm\nend\n");
  TestHost host;
  vm::ErrorText why;
  using K = vm::ArgKind;
  {
    const vm::BuiltinTable same = alteredTable(99, {});
    vm::Vm machine(same, host);
    CHECK(machine.load(program, why));
  }
  {
    const vm::BuiltinTable renamed = alteredTable(5, {"number", {spec(K::Length, "value")}, 0, "records a length"});
    vm::Vm machine(renamed, host);
    CHECK_FALSE(machine.load(program, why));
    CHECK(why.view() == "the program was compiled against another command table: command 5 is 'num' in the program but 'number' in the registered table");
  }
  {
    const vm::BuiltinTable retyped = alteredTable(5, {"num", {spec(K::Angle, "value")}, 0, "records an angle"});
    vm::Vm machine(retyped, host);
    CHECK_FALSE(machine.load(program, why));
    CHECK(why.view() == "command 'num' has another signature in the program ('num length flags=0') than in the registered table ('num angle flags=0')");
  }
  {
    const vm::BuiltinTable flagged = alteredTable(0, {"noop", {}, vm::kMoves, "nothing"});
    vm::Vm machine(flagged, host);
    CHECK_FALSE(machine.load(program, why));
    CHECK(why.view() == "command 'noop' has another signature in the program ('noop flags=0') than in the registered table ('noop flags=1')");
  }
  {
    const vm::BuiltinTable shorter = alteredTable(99, {}, true);
    vm::Vm machine(shorter, host);
    CHECK_FALSE(machine.load(program, why));
    CHECK(why.view() == "the program was compiled against a table of 9 commands, but 8 are registered");
  }
}
