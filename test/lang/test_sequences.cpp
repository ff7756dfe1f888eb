// The Table II sequence and thousands of mutations of it: the static checker's verdict and the
// runtime's refusals must agree with the brute-force simulation in table2.cpp.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "builtins/standard.hpp"
#include "lang/statecheck.hpp"
#include "runtime/database.hpp"
#include "runtime/labseq.hpp"
#include "test/lang/table2.hpp"
#include "test/runtime/fake_robot.hpp"

namespace fs = std::filesystem;
using namespace labseq;

namespace {

vm::BuiltinTable standardTable() {
  vm::BuiltinTable t;
  builtins::registerStandard(t, nullptr);
  return t;
}

struct ShippedDb {
  vm::BuiltinTable table = standardTable();
  Database db{{"scripts", "stdlib"}, table};
  ShippedDb() {
    db.setAnalysis(lang::checkStateMachine);
    db.refresh();
  }
};

uint32_t indexOf(const vm::Program& p, const std::string& name) {
  int i = p.findFunction(name);
  REQUIRE_MESSAGE(i >= 0, "no function " << name);
  return static_cast<uint32_t>(i);
}

std::string conditionText(const vm::Program& p, const std::vector<std::pair<uint16_t, uint16_t>>& list) {
  std::vector<std::string> items;
  for (auto [a, v] : list) items.push_back(p.attributes[a].name + "=" + p.attributes[a].values[v]);
  std::sort(items.begin(), items.end());
  std::string s;
  for (auto& i : items) s += i + ";";
  return s;
}

std::string conditionText(const std::vector<std::pair<std::string, std::string>>& list) {
  std::vector<std::string> items;
  for (auto& [a, v] : list) items.push_back(a + "=" + v);
  std::sort(items.begin(), items.end());
  std::string s;
  for (auto& i : items) s += i + ";";
  return s;
}

}  // namespace

TEST_CASE("the shipped actions carry Table II's checkstate exactly and the sequence lints clean") {
  ShippedDb s;
  REQUIRE_MESSAGE(s.db.program(), "the shipped database must pass lint");
  const vm::Program& p = *s.db.program();
  CHECK(s.db.diagnostics().errorCount() == 0);
  CHECK(s.db.diagnostics().warningCount() == 0);
  for (const auto& a : table2::actions()) {
    const vm::Function& fn = *p.functions[indexOf(p, a.name)];
    REQUIRE_MESSAGE(fn.hasRule, a.name << " has no checkstate");
    CHECK_MESSAGE(conditionText(p, fn.rule.requires_) == conditionText(a.requires_), a.name);
    CHECK_MESSAGE(conditionText(p, fn.rule.changes) == conditionText(a.changes), a.name);
  }
  for (const auto& [attr, value] : table2::initial()) {
    int a = p.findAttribute(attr);
    REQUIRE(a >= 0);
    CHECK(p.attributes[static_cast<std::size_t>(a)].values[p.attributes[static_cast<std::size_t>(a)].initial] == value);
    CHECK(p.attributes[static_cast<std::size_t>(a)].reasonability == table2::isReasonability(attr));
  }
  // SampleManagement calls exactly the sequence of Table II.
  const vm::Function& seq = *p.functions[indexOf(p, "SampleManagement")];
  std::vector<std::string> calls;
  for (const auto& in : seq.code)
    if (in.op == vm::Op::CALL) calls.push_back(p.functions[in.b]->name);
  CHECK(calls == table2::sequence());
}

TEST_CASE("static verdict agrees with the concrete simulation on every mutation") {
  ShippedDb s;
  REQUIRE(s.db.program());
  const vm::Program& p = *s.db.program();
  lang::StateChecker checker(p);
  auto all = table2::mutations(2000);
  REQUIRE(all.size() > 3000);
  std::size_t failing = 0;
  for (const auto& calls : all) {
    std::vector<uint32_t> ids;
    for (const auto& c : calls) ids.push_back(indexOf(p, c));
    std::vector<lang::CallFinding> findings;
    checker.checkCalls(ids, &findings);
    std::string attribute;
    std::size_t oracle = table2::firstFailure(calls, &attribute);
    // The first call the checker proves to fail (on any attribute) is the oracle's first failure.
    std::size_t firstFails = 0;
    for (const auto& f : findings)
      if (f.verdict == lang::Verdict::Fails && (!firstFails || f.step < firstFails)) firstFails = f.step;
    INFO("sequence of " << calls.size() << " calls, oracle fails at " << oracle);
    CHECK(firstFails == oracle);
    // Without callif every value is known: nothing is merely "may fail".
    for (const auto& f : findings) CHECK(f.verdict == lang::Verdict::Fails);
    if (oracle) {
      ++failing;
      bool named = false;
      for (const auto& f : findings)
        if (f.step == oracle && p.attributes[f.attribute].name == attribute) named = true;
      CHECK(named);
    }
  }
  CHECK(failing > all.size() / 2);  // most mutations of a tight sequence break it
}

TEST_CASE("the runtime refuses exactly the calls the simulation says fail, before anything moves") {
  // The process-control system invokes the actions one by one; the live state machine decides.
  // Thousands of journaled commits: on tmpfs where there is one (durability is tested elsewhere).
  fs::path root = fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
  fs::path dir = root / ("labseq-mutations-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Every motion takes one poll: anything that would move shows up as a command.
  test::FakeRobot robot;
  robot.ticks = 1;
  std::string error;
  Runtime::Options options;
  options.roots = {"scripts", "stdlib"};
  options.journal = dir / "journal.db";
  options.createJournal = true;  // dir is fresh
  auto rt = Runtime::open(options, robot, robot, error);
  REQUIRE_MESSAGE(rt, error);
  int builtinsRun = 0;
  rt->setObserver([](void* user, const vm::Event& e) {
    if (e.kind == vm::EventKind::BuiltinStart) ++*static_cast<int*>(user);
  }, &builtinsRun);

  auto& sm = rt->stateMachine();
  auto all = table2::mutations(0);
  for (std::size_t k = 0; k < all.size(); ++k) {
    // Back to the declared initial state, as an operator would set it.
    for (state::AttrIndex a = 0; a < sm.schema().size(); ++a)
      if (sm.value(a) != sm.schema().attribute(a).initial)
        REQUIRE(sm.overrideValue(a, sm.schema().attribute(a).initial, "reset for the next mutation", "test"));
    std::string attribute;
    std::size_t oracle = table2::firstFailure(all[k], &attribute);
    INFO("mutation " << k << ": oracle fails at step " << oracle);
    std::size_t refusedAt = 0;
    for (std::size_t i = 0; i < all[k].size() && !refusedAt; ++i) {
      builtinsRun = 0;
      RunRequest request;
      request.function = all[k][i];
      REQUIRE_FALSE(rt->start(request));
      vm::RunState st = rt->run();
      while (st == vm::RunState::Suspended) st = rt->resume();
      if (st == vm::RunState::Failed) {
        refusedAt = i + 1;
        CHECK(builtinsRun == 0);
        CHECK(rt->outcome().failure == Failure::StateRefused);
        std::string why = rt->outcome().message;
        CHECK(why.find("requires " + attribute + "=") != std::string::npos);
        CHECK(why.find("but " + attribute + " is") != std::string::npos);
      } else {
        CHECK(st == vm::RunState::Finished);
      }
    }
    CHECK(refusedAt == oracle);
  }
  rt.reset();
  fs::remove_all(dir);
}
