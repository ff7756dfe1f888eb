#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "devices/lab/world.hpp"

using namespace labseq::lab;

namespace {

bool hasEvent(const SimRobot& r, const std::string& text) {
  for (const auto& e : r.events())
    if (e.find(text) != std::string::npos) return true;
  return false;
}

struct Run {
  std::unique_ptr<World> world;
  RunResult result;
};

Run dryRun(LabOptions o = {}, std::vector<std::string> roots = {"scripts", "stdlib"}, const std::string& fn = "SampleManagement") {
  Run r;
  r.world = std::make_unique<World>(o, roots);
  std::string why;
  REQUIRE_MESSAGE(r.world->load(why), why);
  r.result = r.world->run(fn);
  return r;
}

// A failed run must end in a safe stop: nothing moves, brakes on (what became unknown is the
// host's rule: docs/host.md, checked case by case).
void checkSafeStop(Run& r, const char* expect) {
  INFO(r.result.error, " at ", r.result.where);
  CHECK_FALSE(r.result.ok);
  CHECK(r.result.error.find(expect) != std::string::npos);
  CHECK(r.result.where.find(".seq:") != std::string::npos);
  CHECK(r.world->robot().brakesOn());
  CHECK_FALSE(r.world->robot().platformMoving());
}

}  // namespace

TEST_CASE("the full SampleManagement dry run succeeds against the simulated lab") {
  Run r = dryRun();
  INFO(r.result.error, " at ", r.result.where);
  REQUIRE(r.result.ok);
  CHECK(r.result.actions.size() == 25);
  CHECK(r.world->describeState() == "holding=charger gripper=empty fridge=closed tubeempty=true centrifugeloaded=false barcode=true");
  const SampleRecord& s = r.world->robot().sample();
  CHECK(s.sampled);
  CHECK(s.spunSeconds >= 60);
  CHECK(s.counted);
  CHECK(s.cellCount > 1e5);
  CHECK(s.viability > 50);
  CHECK(s.barcodeRead);
  CHECK(s.supernatantTube.rfind("BC", 0) == 0);
  CHECK(s.fridgePlace == "freezer slot2");
  CHECK(r.world->robot().brakesOn());
  CHECK(r.world->robot().parked());
  CHECK(r.world->robot().minJointMargin() > 0.05);
  CHECK(r.result.simSeconds > 300);
  // every command of the timeline has a place in the scripts and a non-negative duration
  for (const auto& t : r.result.timeline) {
    CHECK(t.line > 0);
    CHECK(t.end >= t.start);
  }
}

TEST_CASE("vision compensates a CEDEX moved by hand by 8 mm and 4 deg (its disk allows 0.8 mm)") {
  LabOptions o;
  o.moved.push_back({"cedex", 0.006, -0.0053, 4.0 * 3.14159265358979 / 180});
  Run r = dryRun(o);
  INFO(r.result.error, " at ", r.result.where);
  CHECK(r.result.ok);
  CHECK(r.world->robot().sample().counted);
}

TEST_CASE("the camera sees the whole residual: a CEDEX standing higher than taught is refused by its look, a slight tilt is not") {
  SUBCASE("raised by 12 mm: its labels image 9 % larger, which the 2-d model cannot explain") {
    LabOptions o;
    o.moved.push_back({"cedex", 0.0, 0.0, 0.0, 0.012});
    Run r = dryRun(o);
    CHECK(hasEvent(r.world->robot(), "device cedex moved by hand: 0.0 mm, 0.0 mm, 0.00 deg, raised 12.0 mm"));
    checkSafeStop(r, "device cedex: confirmmodel cedex does not match: LSE");
    CHECK(r.result.error.find("above the limit") != std::string::npos);
    CHECK(r.result.where.find("PickCedexCedex") != std::string::npos);
    CHECK_FALSE(r.world->robot().sample().counted);
  }
  SUBCASE("raised by 0.5 mm and tilted by 0.3 deg: within what the look and the disk allow") {
    LabOptions o;
    o.moved.push_back({"cedex", 0.002, -0.001, 1.0 * 3.14159265358979 / 180, 0.0005, 0.3 * 3.14159265358979 / 180, 0.0});
    Run r = dryRun(o);
    INFO(r.result.error, " at ", r.result.where);
    CHECK(r.result.ok);
    CHECK(r.world->robot().sample().counted);
  }
}

TEST_CASE("a tube inserted with more misalignment than the device allows is a collision fault") {
  const auto dir = std::filesystem::temp_directory_path() / "labseq_test_lab_misaligned";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "misaligned.seq") << "trsf sideways = 0 1.5mm 0 0 0 0\n"
                                           "function MisalignedInsert\n"
                                           "  checkstate REQUIRES holding=charger CHANGES holding=false\n"
                                           "  newtrsf d 0 0 0 0 0 0\n"
                                           "  mobile forward -300mm\n"
                                           "  call GoTo cedex d\n"
                                           "  call PickTubeAt cedex d cedex_grip\n"
                                           "  movej cedex * d * cedex_grip * sideways * above\n"
                                           "  pushspeed 0.2\n"
                                           "  move cedex * d * cedex_grip * sideways\n"
                                           "  popspeed\n"
                                           "end\n";
  Run r = dryRun({}, {"scripts", "stdlib", dir.string()}, "MisalignedInsert");
  checkSafeStop(r, "collision");
  CHECK(r.result.error.find("cedex disk") != std::string::npos);
  CHECK(r.result.error.find("allows 0.80 mm") != std::string::npos);
  CHECK(r.result.where.find("misaligned.seq:10") != std::string::npos);
}

TEST_CASE("faults end in a safe stop naming the line and device, or in a documented recovery") {
  auto with = [](FaultKind k, uint64_t seed) {
    LabOptions o;
    o.fault = k;
    o.faultSeed = seed;
    return dryRun(o);
  };
  SUBCASE("barcode unreadable a few times: the tube is turned until the scanner reads it") {
    Run r = with(FaultKind::BarcodeUnreadable, 5);
    CHECK(r.result.ok);
    CHECK(hasEvent(r.world->robot(), "fault: the scanner failed to read"));
    CHECK(r.world->robot().sample().barcodeRead);
  }
  SUBCASE("an obstacle on the path: the platform waits long enough for a person to pass, then goes on") {
    for (uint64_t seed : {1, 4}) {  // a person stands 17 s, 38 s: the default limit is 300 s
      Run r = with(FaultKind::Obstacle, seed);
      CHECK_MESSAGE(r.result.ok, r.result.error);
      CHECK(hasEvent(r.world->robot(), "the platform stopped for an obstacle"));
      CHECK(hasEvent(r.world->robot(), "is gone: the platform drives on"));
    }
  }
  SUBCASE("an obstacle that stays past the configured limit: a safe stop, and nothing else is unknown") {
    LabOptions o;
    o.fault = FaultKind::Obstacle;
    o.faultSeed = 4;  // 38 s
    o.obstacleTimeout = 20;
    Run r = dryRun(o);
    checkSafeStop(r, "obstacle in the path");
    // Nothing touched the gripper: if the interrupted action named it, its sensor re-established it.
    CHECK(r.world->describeState().find("gripper=unknown") == std::string::npos);
  }
  SUBCASE("a device moved by hand up to 1 cm / 5 deg: vision compensates") {
    for (uint64_t seed : {1, 2}) {
      Run r = with(FaultKind::DeviceMoved, seed);
      CHECK(hasEvent(r.world->robot(), "moved by hand"));
      CHECK_MESSAGE(r.result.ok, r.result.error);
    }
  }
  SUBCASE("vision model not found") {
    Run r = with(FaultKind::ModelNotFound, 3);
    checkSafeStop(r, "confirmmodel");
    CHECK(r.result.error.find("device freezer") != std::string::npos);
  }
  SUBCASE("force limit hit") {
    Run r = with(FaultKind::ForceLimit, 1);
    checkSafeStop(r, "force limit");
    CHECK(r.result.error.find("cedex") != std::string::npos);
  }
  SUBCASE("centrifuge lid stuck") {
    Run r = with(FaultKind::LidStuck, 1);
    checkSafeStop(r, "does not open");
    CHECK(r.result.error.find("centrifuge") != std::string::npos);
  }
  SUBCASE("CAN frame timeout while driving: the state stays as it was (nothing the arm holds changed)") {
    Run r = with(FaultKind::CanTimeout, 3);
    checkSafeStop(r, "CAN");
    CHECK(r.result.error.find("mobile move") != std::string::npos);
    CHECK(r.world->describeState().find("gripper=unknown") == std::string::npos);
  }
  SUBCASE("tube dropped: the gripper is re-established as empty from its sensor, holding is unknown") {
    Run r = with(FaultKind::TubeDropped, 3);
    checkSafeStop(r, "slipped out of the gripper");
    CHECK(r.world->describeState().find("gripper=empty") != std::string::npos);
    CHECK(r.world->describeState().find("holding=unknown") != std::string::npos);
    REQUIRE(r.result.outcome.reestablished.size() == 1);
    CHECK(r.result.outcome.reestablished[0].rfind("gripper=empty", 0) == 0);
  }
}

TEST_CASE("stations in the scripts must agree with the lab map") {
  const auto dir = std::filesystem::temp_directory_path() / "labseq_test_lab_station";
  std::filesystem::create_directories(dir);
  std::ifstream in("scripts/lab.map");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string line = "station sampler     1.20 4.75  90deg";
  REQUIRE(text.find(line) != std::string::npos);
  text.replace(text.find(line), line.size(), "station sampler     1.30 4.75  90deg");  // 10 cm off the script's
  std::ofstream(dir / "lab.map") << text;
  LabOptions o;
  o.mapFile = (dir / "lab.map").string();
  World w(o);
  std::string why;
  CHECK_FALSE(w.load(why));
  CHECK(why.find("station of device 'sampler' conflicts") != std::string::npos);
}
