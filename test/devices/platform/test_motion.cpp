#include "devices/platform/dry_run.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <random>

using namespace labseq::platform;
using labseq::ActionStatus;
using labseq::Result;

namespace {

Map lab() {
  auto m = Map::load("scripts/lab.map");
  REQUIRE_MESSAGE(m.ok(), (m.ok() ? "" : m.error().message));
  return *m;
}

double p95(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(0.95 * static_cast<double>(v.size() - 1))];
}

}  // namespace

TEST_CASE("mobile move visits every station of lab.map") {
  const Map map = lab();
  DryRun dr(map);
  dr.place(map.station("charger")->pose);
  dr.step(0.01);
  for (const Station& s : map.stations()) {
    CAPTURE(s.name);
    REQUIRE(dr.platform.startMove(s.name).ok());
    REQUIRE(dr.run(0.01, 120) == ActionStatus::Succeeded);
    const Deviation truth = dr.trueDeviation(), reported = dr.platform.deviation();
    CHECK(std::hypot(truth.dx, truth.dy) < 0.005);
    CHECK(std::abs(truth.dphi) < 0.3 * M_PI / 180);
    // The reported deviation is what the arm compensates: it must match the true one.
    CHECK(std::hypot(reported.dx - truth.dx, reported.dy - truth.dy) < 0.003);
    CHECK(std::abs(reported.dphi - truth.dphi) < 0.2 * M_PI / 180);
  }
}

TEST_CASE("mobile forward drives straight, backwards too, and refuses to hit a bench") {
  const Map map = lab();
  DryRun dr(map);
  const Pose2 start{4.0, 4.2, 0.0};
  dr.place(start);
  dr.step(0.01);
  REQUIRE(dr.platform.startForward(0.8).ok());
  REQUIRE(dr.run(0.01, 30) == ActionStatus::Succeeded);
  CHECK(dr.sim.truth().x - start.x == doctest::Approx(0.8).epsilon(0.005));
  CHECK(std::abs(dr.sim.truth().y - start.y) < 0.003);
  REQUIRE(dr.platform.startForward(-1.5).ok());
  REQUIRE(dr.run(0.01, 30) == ActionStatus::Succeeded);
  CHECK(dr.sim.truth().x - start.x == doctest::Approx(-0.7).epsilon(0.005));
  CHECK(std::abs(dr.trueDeviation().dphi) < 0.3 * M_PI / 180);
  const Result<> into = dr.platform.startForward(-3.0);  // through the west wall
  REQUIRE_FALSE(into.ok());
  CHECK(into.error().message.find("into an obstacle") != std::string::npos);
  CHECK_FALSE(dr.platform.startForward(9.0).ok());
}

TEST_CASE("start refuses unknown stations and goals that cannot be reached") {
  const Map map = lab();
  DryRun dr(map);
  dr.place(map.station("charger")->pose);
  dr.step(0.01);
  const Result<> unknown = dr.platform.startMove("incubator");
  REQUIRE_FALSE(unknown.ok());
  CHECK(unknown.error().message.find("unknown station 'incubator' (known: charger, sampler") == 0);
  const Result<> inside = dr.platform.startMoveTo({3.0, 0.9, 0.0});
  REQUIRE_FALSE(inside.ok());
  CHECK(inside.error().message.find("inside obstacle 'bench_south'") != std::string::npos);
  CHECK(dr.step(0.01) == ActionStatus::Idle);  // nothing moves
}

TEST_CASE("an obstacle in the corridor stops the platform, which resumes when it is gone") {
  const Map map = lab();
  DryRun dr(map);
  dr.place({1.0, 4.2, 0.0});
  dr.step(0.01);
  std::vector<ObstacleEvent> events;
  dr.platform.onObstacle([&](const ObstacleEvent& e) { events.push_back(e); });
  REQUIRE(dr.platform.startMoveTo({6.0, 4.2, 0.0}));
  for (int i = 0; i < 200; ++i) REQUIRE(dr.step(0.01) == ActionStatus::Running);
  const double xSeen = dr.sim.truth().x;
  const int person = dr.sim.addObstacle({xSeen + 1.2, 4.25}, 0.2);
  for (int i = 0; i < 300; ++i) REQUIRE(dr.step(0.01) == ActionStatus::Running);
  REQUIRE(events.size() == 1);
  CHECK(events[0].kind == ObstacleEvent::Blocked);
  CHECK(dr.platform.waitingForObstacle());
  CHECK(std::abs(dr.sim.wheelSpeedRight()) < 1e-9);   // at rest
  CHECK(dr.sim.truth().x + 0.4 < xSeen + 1.2 - 0.2);  // and never touched the person
  dr.sim.removeObstacle(person);
  const ActionStatus st = dr.run(0.01, 60);
  CHECK(st == ActionStatus::Succeeded);
  REQUIRE(events.size() == 2);
  CHECK(events[1].kind == ObstacleEvent::Cleared);
  CHECK(events[1].time - events[0].time >= 3.0);
  CHECK(std::hypot(dr.trueDeviation().dx, dr.trueDeviation().dy) < 0.005);
}

TEST_CASE("an obstacle that stays makes the action fail after the timeout") {
  const Map map = lab();
  PlatformConfig cfg;
  cfg.obstacleTimeout = 2.0;
  DryRun dr(map, {}, cfg);
  dr.place({1.0, 4.2, 0.0});
  dr.step(0.01);
  double blockedAt = -1;
  dr.platform.onObstacle([&](const ObstacleEvent& e) { blockedAt = e.time; });
  REQUIRE(dr.platform.startMoveTo({6.0, 4.2, 0.0}));
  dr.sim.addObstacle({2.3, 4.1}, 0.2);
  double t = dr.platform.time();
  ActionStatus st = ActionStatus::Running;
  while (st == ActionStatus::Running && t < 20) {
    st = dr.step(0.01);
    t += 0.01;
  }
  CHECK(st == ActionStatus::Failed);
  REQUIRE(blockedAt > 0);
  CHECK(t - blockedAt == doctest::Approx(2.0).epsilon(0.02));
  CHECK(std::string(dr.platform.failure()).find("obstacle in the path for 2.0 s") == 0);
}

TEST_CASE("halt brings the platform to rest") {
  const Map map = lab();
  DryRun dr(map);
  dr.place(map.station("charger")->pose);
  dr.step(0.01);
  REQUIRE(dr.platform.startMove("cedex"));
  for (int i = 0; i < 400; ++i) dr.step(0.01);
  dr.platform.halt();
  for (int i = 0; i < 100; ++i) CHECK(dr.step(0.01) == ActionStatus::Idle);
  CHECK(dr.sim.wheelSpeedRight() == 0.0);
  CHECK(dr.sim.wheelSpeedLeft() == 0.0);
}

// The accuracy figure (also printed by bench_platform): 100 random missions to random free poses.
TEST_CASE("accuracy over 100 random missions: p95 stop error < 5 mm and < 0.3 degrees") {
  const Map map = lab();
  SimConfig sc;
  sc.seed = 2026;
  DryRun dr(map, sc);
  dr.place(map.station("charger")->pose);
  dr.step(0.01);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(0.5, 7.5), uy(0.5, 5.5), ua(-M_PI, M_PI);
  std::vector<double> pos, head, rep;
  while (pos.size() < 100) {
    const Pose2 goal{ux(rng), uy(rng), ua(rng)};
    if (!dr.platform.planner().pointFree(goal.position())) continue;
    if (!dr.platform.startMoveTo(goal)) continue;  // e.g. an enclosed pocket
    REQUIRE(dr.run(0.01, 120) == ActionStatus::Succeeded);
    const Deviation t = dr.trueDeviation(), r = dr.platform.deviation();
    pos.push_back(std::hypot(t.dx, t.dy));
    head.push_back(std::abs(t.dphi));
    rep.push_back(std::hypot(r.dx - t.dx, r.dy - t.dy));
  }
  MESSAGE("p95 position error " << p95(pos) * 1e3 << " mm, heading " << p95(head) * 180 / M_PI
                                << " deg, reported-vs-true deviation " << p95(rep) * 1e3 << " mm");
  CHECK(p95(pos) < 0.005);
  CHECK(p95(head) < 0.3 * M_PI / 180);
  CHECK(p95(rep) < 0.003);
}

TEST_CASE("stations added from a script's device blocks are planned to like the map's") {
  Map map = lab();
  // As in scripts/lab.seq: two extra racks on the south bench and a repeated map station.
  REQUIRE(map.addStation("cedexstorage", {3.70, 1.25, -M_PI / 2}, "lab.seq:93"));
  REQUIRE(map.addStation("barcodestorage", {4.40, 1.25, -M_PI / 2}, "lab.seq:104"));
  REQUIRE(map.addStation("fridge", {5.50, 1.35, -M_PI / 2}, "lab.seq:114"));
  DryRun dr(map);
  dr.place(map.station("centrifuge")->pose);
  dr.step(0.01);
  for (const char* s : {"cedexstorage", "barcodestorage", "fridge"}) {
    CAPTURE(s);
    REQUIRE(dr.platform.startMove(s));
    REQUIRE(dr.run(0.01, 120) == ActionStatus::Succeeded);
    CHECK(std::hypot(dr.trueDeviation().dx, dr.trueDeviation().dy) < 0.005);
  }
}

TEST_CASE("UnparkCharger / ParkCharger: mobile forward -300mm off the charger, then back") {
  const Map map = lab();
  DryRun dr(map);
  const Pose2 charger = map.station("charger")->pose;
  dr.place(charger);
  dr.step(0.01);
  REQUIRE(dr.platform.startForward(-0.300));
  REQUIRE(dr.run(0.01, 30) == ActionStatus::Succeeded);
  // Heading 180 deg: backwards is east.
  CHECK(dr.sim.truth().x - charger.x == doctest::Approx(0.300).epsilon(0.01));
  CHECK(std::abs(dr.platform.deviation().dx) < 0.003);
  REQUIRE(dr.platform.startMove("charger"));
  REQUIRE(dr.run(0.01, 60) == ActionStatus::Succeeded);
  CHECK(std::hypot(dr.trueDeviation().dx, dr.trueDeviation().dy) < 0.005);
}
