// Issue 13, findings 1-7: the one host's policy (docs/host.md) seen through the dry run
// (lab::World), the embedding API (labseq::Runtime) and the server in-process over the simulated lab.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>

#include "devices/lab/world.hpp"
#include "test/devices/lab/sim_rig.hpp"

using namespace labseq;
using namespace labseq::lab;
using labseq::test::json;

namespace {

// A folder of extra scripts beside {"scripts", "stdlib"}.
std::string scriptRoot(const std::string& name, const std::string& text) {
  const std::string dir = test::tmpDir(name);
  std::ofstream(dir + "/extra.seq") << text;
  return dir;
}

// Runs a request on the host to its end, as World::run does, but with any caller.
Outcome runOn(Runtime& rt, SimRobot& robot, const RunRequest& request, std::optional<Refusal>* refused = nullptr) {
  if (auto r = rt.start(request)) {
    if (refused) *refused = r;
    return Outcome{};
  }
  vm::RunState st = rt.run();
  while (st == vm::RunState::Suspended) st = rt.resume();
  robot.settle();
  return rt.outcome();
}

RunRequest operatorCall(std::string function, std::vector<std::string> args = {}) {
  RunRequest r;
  r.function = std::move(function);
  r.args = std::move(args);
  r.caller = Caller::Operator;
  r.who = "test operator";
  return r;
}

bool hasMeasured(const Runtime& rt, const std::string& name) {
  auto m = rt.measured();
  return std::any_of(m.begin(), m.end(), [&](const auto& p) { return p.first == name; });
}

bool contains(const std::vector<std::string>& v, const std::string& prefix) {
  return std::any_of(v.begin(), v.end(), [&](const std::string& s) { return s.rfind(prefix, 0) == 0; });
}

struct Ending {
  bool ok = false;
  std::string failedStep, message, state;
};

Ending wholeSequence(const LabOptions& o) {
  World w(o);
  std::string why;
  REQUIRE_MESSAGE(w.load(why), why);
  RunResult r = w.run("SampleManagement");
  Ending e{r.ok, {}, r.error, w.describeState()};
  for (const auto& a : r.actions)
    if (!a.ok) e.failedStep = a.name;
  return e;
}

}  // namespace

TEST_CASE("finding 1: the 25 steps invoked one by one end as SampleManagement does, and what was measured persists") {
  const auto steps = test::sampleManagementSteps();
  REQUIRE(steps.size() == 25);
  // Seeds that move the devices held under through a measured transform (dsampler, dpipette,
  // dscanner): the old host lost it between HoldTube* and TakeTube* ("collision: the pipette
  // needle hit the rim"); and one that moves the freezer.
  const std::pair<uint64_t, std::string> seeds[] = {{1, "sampler"}, {3, "pipette"}, {5, "pipette"}, {6, "scanner"}, {2, "freezer"}};
  for (const auto& [seed, device] : seeds) {
    CAPTURE(seed);
    LabOptions o;
    o.fault = FaultKind::DeviceMoved;
    o.faultSeed = seed;
    const Ending whole = wholeSequence(o);
    World w(o);
    std::string why;
    REQUIRE_MESSAGE(w.load(why), why);
    REQUIRE_FALSE(w.robot().events().empty());
    CHECK(w.robot().events()[0].find("device " + device + " moved by hand") != std::string::npos);
    Ending one{true, {}, {}, {}};
    for (std::size_t i = 0; i < steps.size(); ++i) {
      RunResult r = w.run(steps[i]);
      if (steps[i] == "HoldTubePipette" && r.ok) {
        CHECK(hasMeasured(w.runtime(), "dpipette"));
      }
      if (i > 0 && steps[i - 1] == "TakeTubePipette" && steps[i] == "LoadAndRunCentrifuge") {
        CHECK_FALSE(hasMeasured(w.runtime(), "dpipette"));  // the platform drove away: no longer valid
      }
      if (!r.ok) {
        one = {false, steps[i], r.error, {}};
        break;
      }
    }
    one.state = w.describeState();
    CHECK_MESSAGE(one.ok == whole.ok, one.message, " / ", whole.message);
    CHECK(one.failedStep == whole.failedStep);
    CHECK(one.message == whole.message);
    CHECK(one.state == whole.state);
  }
}

TEST_CASE("finding 1: a reopened host restores what was measured, unless the last execution was interrupted") {
  const std::string dir = test::tmpDir("host-measured");
  Runtime::Options o;
  o.roots = {"scripts", "stdlib"};
  o.journal = dir + "/journal";
  o.createJournal = true;
  LabOptions lo;
  std::vector<std::pair<std::string, Eigen::Isometry3d>> before;
  {
    SimRobot robot(lo);
    std::string why;
    auto rt = Runtime::open(o, robot.robot(), robot.robot(), why);
    REQUIRE_MESSAGE(rt, why);
    for (const char* step : {"UnparkCharger", "PickCedexCedex", "PlaceCedexWaste", "PickTubeStorage", "HoldTubeSampler"}) {
      RunRequest r;
      r.function = step;
      Outcome out = runOn(*rt, robot, r);
      REQUIRE_MESSAGE(out.failure == Failure::None, step, ": ", out.message);
    }
    REQUIRE(hasMeasured(*rt, "dsampler"));
    before = rt->measured();
  }
  o.createJournal = false;
  {
    SimRobot robot(lo);
    std::string why;
    auto rt = Runtime::open(o, robot.robot(), robot.robot(), why);
    REQUIRE_MESSAGE(rt, why);
    auto after = rt->measured();
    REQUIRE(after.size() == before.size());
    for (std::size_t i = 0; i < after.size(); ++i) {
      CHECK(after[i].first == before[i].first);
      CHECK(after[i].second.isApprox(before[i].second, 1e-9));
    }
    CHECK(rt->describeState().find("holding=sampler") != std::string::npos);
    // Interrupted: the process ends while TakeTubeSampler runs (suspended on its first motion).
    REQUIRE_FALSE(rt->start("TakeTubeSampler"));
    REQUIRE(rt->run() == vm::RunState::Suspended);
  }
  {
    SimRobot robot(lo);
    std::string why;
    auto rt = Runtime::open(o, robot.robot(), robot.robot(), why);
    REQUIRE_MESSAGE(rt, why);
    CHECK(rt->measured().empty());
  }
}

TEST_CASE("finding 2: operator lines over the server are checked against the live state") {
  test::SimRig rig("host-live", {});
  auto c = rig.client();
  json a = test::runToEnd(*c, "exec", {{"source", "call UnparkCharger"}});
  REQUIRE_MESSAGE(a.value("status", "") == "finished", a.dump());
  CHECK(test::call(*c, "state")["result"]["attributes"]["holding"] == "false");
  json b = test::runToEnd(*c, "exec", {{"source", "call ParkCharger"}});
  CHECK_MESSAGE(b.value("status", "") == "finished", b.dump());
  CHECK(test::call(*c, "state")["result"]["attributes"]["holding"] == "charger");
}

TEST_CASE("finding 3: the dry run refuses a reasonability REQUIRES at run time, as the server does") {
  const std::string extra = scriptRoot("host-twice",
                                       "function SamplerTwice\n"
                                       "  call UnparkCharger\n  call PickCedexCedex\n  call PlaceCedexWaste\n  call PickTubeStorage\n"
                                       "  call HoldTubeSampler\n  call TakeTubeSampler\n  call HoldTubeSampler\nend\n");
  World w({}, {"scripts", "stdlib", extra});
  std::string why;
  REQUIRE_MESSAGE(w.load(why), why);
  RunResult r = w.run("SamplerTwice");
  CHECK_FALSE(r.ok);
  CHECK(r.outcome.failure == Failure::StateRefused);
  REQUIRE(r.outcome.refusal.size() == 1);
  CHECK(r.outcome.refusal[0].attribute == "tubeempty");
  CHECK(r.outcome.refusal[0].required == "true");
  CHECK(r.outcome.function == "HoldTubeSampler");
  REQUIRE(r.actions.size() == 7);
  CHECK_FALSE(r.actions.back().ok);
  CHECK(w.describeState().find("holding=false gripper=nunc") != std::string::npos);  // refused: unchanged

  test::SimRig rig("host-twice-server", {}, 0, 1, {"scripts", "stdlib", extra});
  auto c = rig.client();
  json end = test::runToEnd(*c, "invoke", {{"function", "SamplerTwice"}});
  CHECK(end.value("status", "") != "finished");
  CHECK(end["error"]["data"]["failures"][0]["attribute"] == "tubeempty");
}

TEST_CASE("finding 4: after a failure only what may have changed is unknown; sensors re-establish the rest") {
  SUBCASE("a dropped tube: gripper=empty from the sensor, holding unknown") {
    LabOptions o;
    o.fault = FaultKind::TubeDropped;
    o.faultSeed = 3;
    World w(o);
    std::string why;
    REQUIRE_MESSAGE(w.load(why), why);
    RunResult r = w.run("SampleManagement");
    CHECK_FALSE(r.ok);
    CHECK(r.error.find("slipped out of the gripper") != std::string::npos);
    const std::string s = w.describeState();
    CHECK(s.find("gripper=empty") != std::string::npos);
    CHECK(s.find("gripper=nunc") == std::string::npos);
    CHECK(s.find("holding=unknown") != std::string::npos);
    CHECK(contains(r.outcome.reestablished, "gripper=empty"));
  }
  SUBCASE("a CAN fault while driving: the gripper stays known") {
    LabOptions o;
    o.fault = FaultKind::CanTimeout;
    o.faultSeed = 3;
    World w(o);
    std::string why;
    REQUIRE_MESSAGE(w.load(why), why);
    RunResult r = w.run("SampleManagement");
    CHECK_FALSE(r.ok);
    CHECK(r.error.find("CAN") != std::string::npos);
    CHECK(r.outcome.device == "platform");
    CHECK_FALSE(contains(r.outcome.unknown, "gripper"));
    CHECK(w.describeState().find("gripper=unknown") == std::string::npos);
  }
  SUBCASE("pushspeed 2 before any motion: failure reported, nothing moved, the state unchanged") {
    const std::string extra = scriptRoot("host-speed2",
                                         "function TooFast(scale: number)\n"
                                         "  checkstate REQUIRES holding=charger CHANGES holding=false\n"
                                         "  pushspeed scale\n  mobile forward -300mm\n  popspeed\nend\n");
    World w({}, {"scripts", "stdlib", extra});
    std::string why;
    REQUIRE_MESSAGE(w.load(why), why);
    const std::string before = w.describeState();
    RunResult r = w.run("TooFast", {"2"});  // the checker cannot see a parameter's value
    CHECK_FALSE(r.ok);
    CHECK_FALSE(r.refused);  // it ran and failed at the pushspeed
    CHECK(r.outcome.command == "pushspeed");
    CHECK_FALSE(r.outcome.moved);
    CHECK(r.outcome.unknown.empty());
    CHECK(w.describeState() == before);
  }
}

TEST_CASE("finding 5: process control cannot invoke an unguarded function; the operator can, and the state follows") {
  World w;
  std::string why;
  REQUIRE_MESSAGE(w.load(why), why);
  for (const char* step : {"UnparkCharger", "PickCedexCedex", "PlaceCedexWaste", "PickTubeStorage", "HoldTubePipette"}) {
    RunResult r = w.run(step);
    REQUIRE_MESSAGE(r.ok, step, ": ", r.error);
  }
  REQUIRE(w.describeState().find("holding=pipette") != std::string::npos);
  RunResult refused = w.run("Leave", {"pipette", "dpipette"});
  REQUIRE(refused.refused);
  CHECK(refused.refused->reason == Refused::OperatorOnly);
  CHECK(w.describeState().find("holding=pipette") != std::string::npos);  // refused: nothing changed

  // As the operator it runs: the arm retreats with the needle still in the tube and stops on the
  // collision. It moved outside any checkstate, so what the state machine vouched for is unknown;
  // the arm is not parked (holding stays unknown) and the gripper's sensor re-establishes the tube.
  Outcome out = runOn(w.runtime(), w.robot(), operatorCall("Leave", {"pipette", "dpipette"}));
  CHECK(out.failure == Failure::DeviceFault);
  CHECK(out.message.find("collision: the pipette needle hit the rim") != std::string::npos);
  CHECK(out.moved);
  CHECK(contains(out.unknown, "holding"));
  CHECK(contains(out.unknown, "fridge"));
  REQUIRE(out.reestablished.size() == 1);
  CHECK(out.reestablished[0].rfind("gripper=nunc", 0) == 0);
  CHECK(w.describeState() == "holding=unknown gripper=nunc fridge=unknown tubeempty=unknown centrifugeloaded=unknown barcode=unknown");

  test::SimRig rig("host-bypass", {});
  auto c = rig.client();
  CHECK(test::errorCode(test::call(*c, "invoke", {{"function", "Leave"}, {"args", {"pipette", "dpipette"}}})) == server::code::kOperatorOnly);
}

TEST_CASE("finding 6: the speed stack unwinds when an invocation fails") {
  const std::string extra = scriptRoot("host-stack",
                                       "function HalfAndFail\n  pushspeed 0.5\n  fail \"on purpose\"\n  popspeed\nend\n"
                                       "function HalfAndBack\n  pushspeed 0.5\n  popspeed\nend\n"
                                       "function HalfAndBadForce\n  pushspeed 0.5\n"
                                       "  fmove [CTRL,fz=-5N] [ABORT,f=30N] sampler * dsampler * sampler_grip * seat\n  popspeed\nend\n");
  SUBCASE("17 failed pushspeed/fail invocations, then a pushspeed works") {
    World w({}, {"scripts", "stdlib", extra});
    std::string why;
    REQUIRE_MESSAGE(w.load(why), why);
    for (int i = 0; i < 17; ++i) {
      Outcome out = runOn(w.runtime(), w.robot(), operatorCall("HalfAndFail"));
      REQUIRE(out.failure == Failure::ScriptFailed);
      CHECK(out.message.find("on purpose") != std::string::npos);
    }
    Outcome out = runOn(w.runtime(), w.robot(), operatorCall("HalfAndBack"));
    CHECK_MESSAGE(out.failure == Failure::None, out.message);
  }
  SUBCASE("after a failed fmove inside a pushspeed the next invocation moves at full speed") {
    // The same action in two labs with the same noise: one after the failed fmove, one without.
    auto pickSeconds = [&](bool failFirst) {
      World w({}, {"scripts", "stdlib", extra});
      std::string why;
      REQUIRE_MESSAGE(w.load(why), why);
      REQUIRE(w.run("UnparkCharger").ok);
      if (failFirst) {
        Outcome bad = runOn(w.runtime(), w.robot(), operatorCall("HalfAndBadForce"));
        REQUIRE(bad.failure != Failure::None);
        // What the failed motion may have changed, the operator re-establishes by hand.
        REQUIRE(w.setState({"holding=false", "gripper=empty"}));
      }
      RunResult r = w.run("PickCedexCedex");
      REQUIRE_MESSAGE(r.ok, r.error);
      double arm = 0;  // seconds of arm motion (a half-speed leak doubles them)
      for (const auto& t : r.timeline)
        if (t.command == "move" || t.command == "fmove") arm += t.end - t.start;
      return arm;
    };
    const double clean = pickSeconds(false), after = pickSeconds(true);
    CHECK(clean > 0);
    CHECK(after < clean * 1.2);
  }
}

TEST_CASE("finding 7: paced runs pace waits (the server at --tick 0.01 and 20x)") {
  test::SimRig rig("host-wait", {}, 0.01, 20);
  auto c = rig.client();
  const auto t0 = std::chrono::steady_clock::now();
  json end = test::runToEnd(*c, "exec", {{"source", "wait 12s"}}, 30);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK_MESSAGE(end.value("status", "") == "finished", end.dump());
  CHECK(wall >= 0.5);  // 12 s / 20 = 0.6 s; a lower bound only
}
