// The simulated laser scanner's ray-casting against known geometry.
#include "devices/platform/sim_scanner.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "devices/platform/random_map.hpp"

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

namespace {

// A random lab: a 10 m x 8 m room, 25 random convex benches and pillars (they may overlap), 20
// reflectors anywhere (some inside benches, some hidden), people and shiny strips.
Map randomScene(std::mt19937& rng) {
  std::string text = "radius 0.3\n"
                     "obstacle south -0.1 -0.1 10.1 -0.1 10.1 0 -0.1 0\n"
                     "obstacle north -0.1 8 10.1 8 10.1 8.1 -0.1 8.1\n"
                     "obstacle west -0.1 0 0 0 0 8 -0.1 8\n"
                     "obstacle east 10 0 10.1 0 10.1 8 10 8\n";
  const std::vector<Polygon> polys = randomConvexPolygons(rng, 25, 10.0, 0.05, 0.8);
  for (size_t i = 0; i < polys.size(); ++i) {
    text += "obstacle p" + std::to_string(i);
    for (const Vec2& v : polys[i]) text += " " + std::to_string(v.x()) + " " + std::to_string(v.y());
    text += "\n";
  }
  std::uniform_real_distribution<double> x(0.1, 9.9), y(0.1, 7.9);
  for (int i = 0; i < 20; ++i) text += "reflector r" + std::to_string(i) + " " + std::to_string(x(rng)) + " " + std::to_string(y(rng)) + "\n";
  auto map = Map::parse(text, "random.map");
  REQUIRE_MESSAGE(map.ok(), map.error().message);
  return *map;
}

bool sameScan(const LaserScan& a, const LaserScan& b) {
  const size_t n = static_cast<size_t>(a.count);
  return a.count == b.count && a.sequence == b.sequence && a.stamp == b.stamp &&
         std::memcmp(a.ranges.data(), b.ranges.data(), n * sizeof(float)) == 0 &&
         std::memcmp(a.intensities.data(), b.intensities.data(), n * sizeof(float)) == 0;
}

SimScannerConfig withCast(SimScannerConfig c, SimScannerConfig::Cast cast, bool reuse) {
  c.cast = cast;
  c.reuseCast = reuse;
  return c;
}

}  // namespace

TEST_CASE("ray-cast: the indexed cast gives the brute-force scan to the bit on 150 random scenes") {
  std::mt19937 rng(20261217);
  std::uniform_real_distribution<double> x(0.0, 10.0), y(0.0, 8.0), phi(-M_PI, M_PI), r(0.1, 0.4);
  int scans = 0, echoes = 0, bright = 0, obstacleBeams = 0, partial = 0;
  for (int scene = 0; scene < 150; ++scene) {
    const Map map = randomScene(rng);
    ScanScene sc(map);
    for (int i = 0; i < scene % 5; ++i) sc.addObstacle({x(rng), y(rng)}, r(rng));
    for (int i = 0; i < scene % 3; ++i) sc.addSpuriousReflector({x(rng), y(rng)});
    SimScannerConfig cfg;  // with noise: both draw the same noise only where both see an echo
    if (scene % 4 == 1) cfg.rangeMax = 4.0;  // beams that reach nothing
    if (scene % 4 == 2) {   // an LMS5xx: 190 deg at 1/6 deg
      cfg.beams = 1141;
      cfg.angleMin = -95.0 * M_PI / 180.0;
      cfg.angleIncrement = M_PI / 180.0 / 6.0;
    }
    const ScannerMount mount{0.3 * (scene % 2), 0.05 * (scene % 3), scene % 2 ? 0.0 : M_PI};
    const uint32_t seed = static_cast<uint32_t>(scene);
    SimScanner indexed(sc, mount, withCast(cfg, SimScannerConfig::Cast::Indexed, true), seed);
    SimScanner brute(sc, mount, withCast(cfg, SimScannerConfig::Cast::BruteForce, false), seed);
    for (int k = 0; k < 6; ++k) {
      const Pose2 at{x(rng), y(rng), phi(rng)};
      indexed.capture(at, k);
      brute.capture(at, k);
      REQUIRE_MESSAGE(sameScan(indexed.latest(), brute.latest()), "scene ", scene, " pose ", k, " (", at.x, ", ", at.y, ", ", at.phi, ")");
      ++scans;
      for (int i = 0; i < brute.latest().count; ++i) {
        const float v = brute.latest().intensities[static_cast<size_t>(i)];
        echoes += brute.latest().ranges[static_cast<size_t>(i)] > 0;
        bright += v > 200;
        partial += v > 110 && v < 200;
        obstacleBeams += v > 30 && v < 75;
      }
    }
  }
  CHECK(scans == 900);
  // the scenes exercised every kind of beam: walls, people, reflectors whole and in part, nothing
  CHECK(echoes > 100000);
  CHECK(bright > 500);
  CHECK(partial > 200);
  CHECK(obstacleBeams > 1000);
}

TEST_CASE("ray-cast: a kept cast gets fresh noise every scan and is cast again when the scanner or the scene moves") {
  const Map map = room("reflector R1 3.5 3.5\nreflector R2 0.5 3.5\n");
  ScanScene scene(map);
  const ScannerMount mount{0.3, 0.0, 0.0};
  SimScanner kept(scene, mount, withCast({}, SimScannerConfig::Cast::Indexed, true), 7);
  SimScanner fresh(scene, mount, withCast({}, SimScannerConfig::Cast::BruteForce, false), 7);  // casts every scan
  double stamp = 0;
  auto both = [&](const Pose2& at) {
    stamp += 0.025;
    kept.capture(at, stamp);
    fresh.capture(at, stamp);
    REQUIRE(sameScan(kept.latest(), fresh.latest()));
  };
  const Pose2 at{2.0, 1.5, 0.4};
  both(at);
  const LaserScan first = kept.latest();
  both(at);
  both(at);
  CHECK(kept.casts() == 1);  // three scans, one cast
  CHECK(fresh.casts() == 3);
  // ... yet every scan is new noise: nearly every beam reads differently from the first scan
  int differ = 0;
  for (size_t i = 0; i < 541; ++i) differ += kept.latest().ranges[i] != first.ranges[i];
  CHECK(differ > 500);
  // a person steps in: cast again, and the scan shows them
  const int person = scene.addObstacle({2.9, 2.2}, 0.2);
  both(at);
  CHECK(kept.casts() == 2);
  both(at);
  CHECK(kept.casts() == 2);
  scene.removeObstacle(person);  // and walks away
  both(at);
  CHECK(kept.casts() == 3);
  scene.addSpuriousReflector({3.9, 1.0});
  both(at);
  CHECK(kept.casts() == 4);
  // the platform moves by a micrometre, then turns by a microradian: cast again each time
  both({at.x + 1e-6, at.y, at.phi});
  CHECK(kept.casts() == 5);
  both({at.x + 1e-6, at.y, at.phi + 1e-6});
  CHECK(kept.casts() == 6);
  both({at.x + 1e-6, at.y, at.phi + 1e-6});
  CHECK(kept.casts() == 6);
  // a silenced scanner takes no scans; back to health it scans the same room
  kept.setHealth(ScannerHealth::Silent);
  fresh.setHealth(ScannerHealth::Silent);
  both({at.x + 1e-6, at.y, at.phi + 1e-6});
  kept.setHealth(ScannerHealth::Ok);
  fresh.setHealth(ScannerHealth::Ok);
  both({at.x + 1e-6, at.y, at.phi + 1e-6});
  CHECK(kept.casts() == 6);
  CHECK(kept.latest().sequence == fresh.latest().sequence);
}
