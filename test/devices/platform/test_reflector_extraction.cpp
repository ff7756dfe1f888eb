// Reflectors found in raw scans: position, shape checks, walls and shiny strips.
#include "devices/platform/dry_run.hpp"
#include "devices/platform/reflector_extraction.hpp"
#include "devices/platform/sim_scanner.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace labseq::platform;

namespace {

Map room(const std::string& extra) {
  auto map = Map::parse("radius 0.3\n"
                        "obstacle south -0.1 -0.1 6.1 -0.1 6.1 0 -0.1 0\n"
                        "obstacle north -0.1 6 6.1 6 6.1 6.1 -0.1 6.1\n"
                        "obstacle west -0.1 0 0 0 0 6 -0.1 6\n"
                        "obstacle east 6 0 6.1 0 6.1 6 6 6\n" +
                            extra,
                        "room.map");
  REQUIRE_MESSAGE(map.ok(), map.error().message);
  return *map;
}

// A synthetic scan at 2 m of wall with beams [first, last] on something bright.
LaserScan wallWithBright(int first, int last, float brightness) {
  LaserScan s;
  s.count = 541;
  s.angleMin = static_cast<float>(-135 * M_PI / 180);
  s.angleIncrement = static_cast<float>(0.5 * M_PI / 180);
  s.rangeMax = 15;
  for (int i = 0; i < s.count; ++i) {
    s.ranges[static_cast<size_t>(i)] = 2.0f;
    s.intensities[static_cast<size_t>(i)] = i >= first && i <= last ? brightness : 90.0f;
  }
  return s;
}

}  // namespace

TEST_CASE("a reflector at a known place is extracted within tolerance, wherever it falls between beams") {
  // The reflector 3 m ahead, moved sideways across two beam spacings (5.2 cm at 3 m) in 21 steps.
  double worstRange = 0, worstBearing = 0;
  for (int step = 0; step <= 20; ++step) {
    const double y = 3.0 + 0.0026 * step;
    const Map map = room("reflector R1 4.5 " + std::to_string(y) + "\n");
    ScanScene scene(map);
    SimScanner scanner(scene, {0, 0, 0}, {}, 7 + static_cast<uint32_t>(step));
    const Pose2 at{1.5, 3.0, 0.0};
    const double trueRange = std::hypot(3.0, y - 3.0), trueBearing = std::atan2(y - 3.0, 3.0);
    for (int scan = 0; scan < 10; ++scan) {
      scanner.capture(at, 0.04 * scan);
      Detection d[8];
      const int n = extractReflectors(scanner.latest(), 0, ReflectorShape{}, d, 8);
      REQUIRE(n == 1);
      CHECK(d[0].scanner == 0);
      worstRange = std::max(worstRange, std::abs(d[0].range - trueRange));
      worstBearing = std::max(worstBearing, std::abs(d[0].bearing - trueBearing));
    }
  }
  MESSAGE("worst range error " << worstRange * 1e3 << " mm, bearing " << worstBearing * 1e3 << " mrad over 210 scans");
  CHECK(worstRange < 0.012);    // 3 sigma of one beam's 4 mm, averaged over 1-2 beams
  CHECK(worstBearing < 0.0035);  // 0.4 of the beam spacing of 8.7 mrad
}

TEST_CASE("a wall alone gives no reflector, nor does an obstacle") {
  const Map map = room("");
  ScanScene scene(map);
  scene.addObstacle({3.0, 4.0}, 0.2);
  SimScanner scanner(scene, {0, 0, 0}, {}, 3);
  for (int scan = 0; scan < 50; ++scan) {
    scanner.capture({3.0, 3.0, 0.3 * scan}, 0.04 * scan);
    Detection d[8];
    CHECK(extractReflectors(scanner.latest(), 0, ReflectorShape{}, d, 8) == 0);
  }
}

TEST_CASE("the run's width must match the reflector's: a shiny strip is refused, a reflector-wide one kept") {
  Detection d[4];
  // 20 beams at 2 m: 35 cm of foil, far wider than 4 cm.
  CHECK(extractReflectors(wallWithBright(200, 219, 235), 1, ReflectorShape{}, d, 4) == 0);
  // 2 beams at 2 m (3.5 cm): a reflector, centred between them, range to its centre.
  REQUIRE(extractReflectors(wallWithBright(300, 301, 235), 1, ReflectorShape{}, d, 4) == 1);
  const LaserScan s = wallWithBright(300, 301, 235);
  CHECK(d[0].scanner == 1);
  CHECK(d[0].bearing == doctest::Approx(s.angleMin + 300.5 * s.angleIncrement));
  CHECK(d[0].range == doctest::Approx(2.018).epsilon(1e-4));  // the hit points lie on the 2 cm cylinder
  // A threshold below the walls' RSSI makes every beam bright but none has a share of foil: nothing.
  ReflectorShape low;
  low.minIntensity = 50;
  CHECK(extractReflectors(wallWithBright(300, 301, 90), 1, low, d, 4) == 0);
  // Dim: paint, not foil.
  CHECK(extractReflectors(wallWithBright(300, 301, 150), 1, ReflectorShape{}, d, 4) == 0);
  // A partly covered neighbour pulls the centre towards it.
  LaserScan partial = wallWithBright(300, 301, 235);
  partial.intensities[302] = 90 + 0.5f * (235 - 90);
  REQUIRE(extractReflectors(partial, 1, ReflectorShape{}, d, 4) == 1);
  CHECK(d[0].bearing > s.angleMin + 300.5 * s.angleIncrement);
  // At most `max` detections.
  LaserScan two = wallWithBright(100, 101, 235);
  two.intensities[400] = two.intensities[401] = 235;
  CHECK(extractReflectors(two, 0, ReflectorShape{}, d, 1) == 1);
  CHECK(extractReflectors(two, 0, ReflectorShape{}, d, 4) == 2);
}

TEST_CASE("the lab's reflectors come out of the platform's scans where the map has them; a spurious one too") {
  auto map = Map::load("scripts/lab.map");
  REQUIRE(map.ok());
  DryRun dr(*map);
  const Pose2 at{3.0, 4.2, 0.0};
  dr.place(at);
  dr.sim.addSpuriousReflector({5.5, 4.5});
  dr.step(0.01);
  int onMap = 0, spurious = 0;
  for (int k = 0; k < 2; ++k) {
    Detection d[64];
    const int n = extractReflectors(dr.sim.scanner(k).latest(), static_cast<uint8_t>(k), ReflectorShape{}, d, 64);
    const ScannerMount& m = dr.sim.scanner(k).mount();
    for (int i = 0; i < n; ++i) {
      const double a = at.phi + m.theta + d[i].bearing;
      const Vec2 p = Vec2(at.x + m.x * std::cos(at.phi), at.y + m.x * std::sin(at.phi)) + d[i].range * Vec2(std::cos(a), std::sin(a));
      double nearest = 1e9;
      for (const Reflector& r : map->reflectors()) nearest = std::min(nearest, (r.position - p).norm());
      if ((p - Vec2(5.5, 4.5)).norm() < 0.02) ++spurious;
      else if (nearest < 0.02) ++onMap;
      else FAIL_CHECK("a detection at (" << p.x() << ", " << p.y() << ") " << nearest << " m from every reflector");
    }
  }
  CHECK(onMap >= 8);
  CHECK(spurious == 1);  // seen by the front scanner only
}
