// Obstacles from scan points the static map does not explain, and the platform's scanner watchdog.
#include "devices/platform/dry_run.hpp"
#include "devices/platform/scan_obstacles.hpp"

#include <doctest/doctest.h>

#include <cstdio>
#include <string>

using namespace labseq::platform;
using labseq::ActionStatus;

namespace {

Map labMap() {
  auto map = Map::load("scripts/lab.map");
  REQUIRE(map.ok());
  return *map;
}

// A scanner that never completes a scan but says it is fine: a stuck driver.
class StuckScanner : public LaserScanner {
 public:
  bool takeScan(LaserScan&) override { return false; }
  ScannerHealth health() const override { return ScannerHealth::Ok; }
};

// A scanner whose driver reports bad telegrams, in its own words.
class GarbledScanner : public LaserScanner {
 public:
  bool takeScan(LaserScan&) override { return false; }
  ScannerHealth health() const override { return ScannerHealth::BadFrame; }
  void healthDetail(char* out, std::size_t size) const override {
    std::snprintf(out, size, "SICK LMS 192.0.2.9:2111: 3 telegrams with a bad checksum in a row");
  }
};

}  // namespace

TEST_CASE("points on the static map are explained, points in free floor are not") {
  const Map map = labMap();
  const ScanObstacles obstacles(map);
  CHECK(obstacles.explained({3.0, 5.30}));   // bench_north's front face
  CHECK(obstacles.explained({3.0, 5.27}));   // 3 cm in front of it: within the tolerance
  CHECK(obstacles.explained({4.5, 0.74}));   // reflector R13's cylinder
  CHECK(obstacles.explained({6.2, 3.1}));    // inside the pillar
  CHECK_FALSE(obstacles.explained({3.0, 5.15}));  // 15 cm in front of the bench
  CHECK_FALSE(obstacles.explained({3.0, 4.2}));   // open floor
  CHECK_FALSE(obstacles.explained({-5.0, 3.0}));  // outside the map: nothing explains it
}

TEST_CASE("an obstacle in the corridor is found from scan points, one beside it is not") {
  const Map map = labMap();
  DryRun dr(map);
  const Pose2 at{3.0, 4.2, 0.0};
  dr.place(at);
  const Corridor ahead{0, 1.2, 0.4};
  dr.step(0.01);
  CHECK(dr.platform.scanObstacles().unexplained() == 0);  // the lab alone: every point is the map
  CHECK_FALSE(dr.platform.scanObstacles().in(ahead, dr.platform.pose()));

  const int person = dr.sim.addObstacle({3.9, 4.3}, 0.15);
  for (int i = 0; i < 3; ++i) dr.step(0.01);  // the next scan
  CHECK(dr.platform.scanObstacles().unexplained() > 5);
  CHECK(dr.platform.scanObstacles().in(ahead, dr.platform.pose()));
  CHECK_FALSE(dr.platform.scanObstacles().in({-1.2, 0, 0.4}, dr.platform.pose()));  // not behind

  dr.sim.removeObstacle(person);
  dr.sim.addObstacle({3.9, 4.9}, 0.15);  // 0.55 m to the side: outside the corridor's 0.4 m
  for (int i = 0; i < 3; ++i) dr.step(0.01);
  CHECK(dr.platform.scanObstacles().unexplained() > 5);  // seen
  CHECK_FALSE(dr.platform.scanObstacles().in(ahead, dr.platform.pose()));  // but not in the way
}

TEST_CASE("a scanner fault while driving stops the platform and says which scanner") {
  const Map map = labMap();
  DryRun dr(map);
  dr.place(map.station("charger")->pose);
  for (int i = 0; i < 10; ++i) dr.step(0.01);
  REQUIRE(dr.platform.startMove("centrifuge").ok());
  for (int i = 0; i < 200; ++i) REQUIRE(dr.step(0.01) == ActionStatus::Running);
  dr.sim.scanner(1).setHealth(ScannerHealth::Disconnected);
  CHECK(dr.step(0.01) == ActionStatus::Failed);
  CHECK(std::string(dr.platform.failure()) == "laser scanner back: disconnected; platform stopped");
  for (int i = 0; i < 100; ++i) dr.step(0.01);
  CHECK(dr.sim.wheelSpeedRight() == 0.0);
  CHECK(dr.sim.wheelSpeedLeft() == 0.0);
  const auto again = dr.platform.startMove("fridge");
  REQUIRE_FALSE(again.ok());
  CHECK(again.error().message == "laser scanner back: disconnected");
}

TEST_CASE("a scanner's fault is told in the driver's words") {
  const Map map = labMap();
  VirtualCanBus bus;
  SimPlatform sim(map, bus.openPort());
  GarbledScanner garbled;
  MobilePlatform platform(map, bus.openPort(), garbled, sim.scanner(1));
  const Pose2 start = map.station("charger")->pose;
  sim.setPose(start);
  platform.setPose(start);
  for (int i = 0; i < 5; ++i) {
    sim.step(0.01);
    platform.step(0.01);
  }
  const auto st = platform.startMove("waste");
  REQUIRE_FALSE(st.ok());
  CHECK(st.error().message == "laser scanner front: bad frames (SICK LMS 192.0.2.9:2111: 3 telegrams with a bad checksum in a row)");
}

TEST_CASE("a scanner that stops delivering scans is a fault: nothing starts") {
  const Map map = labMap();
  VirtualCanBus bus;
  SimPlatform sim(map, bus.openPort());
  StuckScanner stuck;
  MobilePlatform platform(map, bus.openPort(), sim.scanner(0), stuck);
  const Pose2 start = map.station("charger")->pose;
  sim.setPose(start);
  platform.setPose(start);
  for (int i = 0; i < 30; ++i) {
    sim.step(0.01);
    platform.step(0.01);
  }
  const auto st = platform.startMove("waste");
  REQUIRE_FALSE(st.ok());
  CHECK(st.error().message == "laser scanner back: no scan for 0.300 s (limit 0.200 s)");
}
