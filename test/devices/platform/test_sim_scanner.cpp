// The simulated laser scanner's ray-casting against known geometry.
#include "devices/platform/sim_scanner.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace labseq::platform;

namespace {

// A 4 m x 4 m room (inner faces at x = 0, x = 4, y = 0, y = 4), 10 cm walls, optional reflector line.
Map room(const char* extra = "") {
  const std::string text = std::string("radius 0.3\n"
                                       "obstacle south -0.1 -0.1 4.1 -0.1 4.1 0 -0.1 0\n"
                                       "obstacle north -0.1 4 4.1 4 4.1 4.1 -0.1 4.1\n"
                                       "obstacle west -0.1 0 0 0 0 4 -0.1 4\n"
                                       "obstacle east 4 0 4.1 0 4.1 4 4 4\n") +
                           extra;
  auto map = Map::parse(text, "room.map");
  REQUIRE_MESSAGE(map.ok(), map.error().message);
  return *map;
}

SimScannerConfig exact() {
  SimScannerConfig c;
  c.rangeSigma = 0;
  c.intensitySigma = 0;
  return c;
}

double beamAngle(const LaserScan& s, int i) { return s.angleMin + i * static_cast<double>(s.angleIncrement); }

}  // namespace

TEST_CASE("ray-cast: every beam of a 541-beam scan meets the walls of a square room where geometry says") {
  const Map map = room();
  ScanScene scene(map);
  SimScanner scanner(scene, {0, 0, 0}, exact(), 1);
  scanner.capture({2.0, 2.0, 0.0}, 0.5);
  LaserScan scan;
  REQUIRE(scanner.takeScan(scan));
  CHECK_FALSE(scanner.takeScan(scan));  // handed out once
  CHECK(scan.count == 541);
  CHECK(scan.stamp == 0.5);
  CHECK(beamAngle(scan, 0) == doctest::Approx(-135 * M_PI / 180));
  CHECK(beamAngle(scan, 540) == doctest::Approx(135 * M_PI / 180).epsilon(1e-6));
  int checked = 0;
  for (int i = 0; i < scan.count; ++i) {
    const double a = beamAngle(scan, i);
    const double expected = std::min(2.0 / std::max(std::abs(std::cos(a)), 1e-12), 2.0 / std::max(std::abs(std::sin(a)), 1e-12));
    CHECK(scan.ranges[static_cast<size_t>(i)] == doctest::Approx(expected).epsilon(1e-5));
    CHECK(scan.intensities[static_cast<size_t>(i)] == doctest::Approx(SimScannerConfig{}.wallIntensity));
    ++checked;
  }
  CHECK(checked == 541);
  CHECK(scan.ranges[270] == doctest::Approx(2.0));                  // straight ahead: the east wall
  CHECK(scan.ranges[270 + 60] == doctest::Approx(2.0 / std::cos(M_PI / 6)).epsilon(1e-5));  // 30 deg left
}

TEST_CASE("ray-cast: the mount turns and shifts the scanner; a rotated platform turns the scan") {
  const Map map = room();
  ScanScene scene(map);
  SimScanner back(scene, {0.3, 0.0, M_PI}, exact(), 1);  // 0.3 m ahead of the centre, looking back
  back.capture({2.0, 1.0, 0.0}, 0);
  CHECK(back.latest().ranges[270] == doctest::Approx(2.3));  // west wall from x = 2.3
  CHECK(back.latest().ranges[450] == doctest::Approx(1.0));  // 90 deg left of looking back: the south wall
  SimScanner front(scene, {0, 0, 0}, exact(), 1);
  front.capture({1.0, 2.0, M_PI / 2}, 0);
  CHECK(front.latest().ranges[270] == doctest::Approx(2.0));  // facing north
  CHECK(front.latest().ranges[90] == doctest::Approx(3.0));   // 90 deg right: the east wall
}

TEST_CASE("ray-cast: an obstacle shadows the wall, out of range reads 0, a reflector reads bright") {
  const Map map = room("reflector R1 3.5 3.5\n");
  ScanScene scene(map);
  SimScannerConfig cfg = exact();
  cfg.rangeMax = 2.5;
  SimScanner scanner(scene, {0, 0, 0}, cfg, 1);
  const int person = scene.addObstacle({3.0, 2.0}, 0.2);
  REQUIRE(person >= 0);
  scanner.capture({2.0, 2.0, 0.0}, 0);
  const LaserScan& s = scanner.latest();
  CHECK(s.ranges[270] == doctest::Approx(0.8));  // the person's near side
  CHECK(s.intensities[270] == doctest::Approx(cfg.obstacleIntensity));
  CHECK(s.ranges[0] == 0.0f);  // the corner at 2.83 m is beyond 2.5 m
  CHECK(s.intensities[0] == 0.0f);
  // The reflector at 45 deg, 1.5 * sqrt(2) = 2.12 m to its centre: the beam through the centre reads
  // the full reflector intensity at the front of the cylinder.
  const int centre = 270 + 90;
  CHECK(s.ranges[static_cast<size_t>(centre)] == doctest::Approx(1.5 * std::sqrt(2.0) - 0.02).epsilon(1e-4));
  CHECK(s.intensities[static_cast<size_t>(centre)] == doctest::Approx(cfg.reflectorIntensity));
  CHECK(s.ranges[static_cast<size_t>(centre + 3)] == 0.0f);  // beside it the walls lie beyond 2.5 m
  scene.removeObstacle(person);
  scanner.capture({2.0, 2.0, 0.0}, 0.04);
  CHECK(scanner.latest().ranges[270] == doctest::Approx(2.0));
  CHECK(scanner.latest().sequence == 2);
}

TEST_CASE("a simulated scanner refuses an impossible beam count, and a fault silences it") {
  const Map map = room();
  ScanScene scene(map);
  SimScannerConfig cfg;
  cfg.beams = LaserScan::kMaxBeams + 1;
  CHECK_THROWS_WITH_AS(SimScanner(scene, {}, cfg, 1), "simulated scanner: 1142 beams (allowed 1..1141)", std::invalid_argument);
  SimScanner ok(scene, {}, {}, 1);
  ok.setHealth(ScannerHealth::Disconnected);
  ok.capture({2, 2, 0}, 0);
  LaserScan scan;
  CHECK_FALSE(ok.takeScan(scan));
  CHECK(ok.health() == ScannerHealth::Disconnected);
}
