// Platform engine figures: EKF update, tangent-graph build and query, control step cost,
// accuracy over 100 missions and at the lab's stations, reflector extraction from one scan. Run from the repository root (it loads scripts/lab.map):
//   build/test/devices/platform/bench_platform [--svg lab.svg]
#include "devices/platform/dry_run.hpp"
#include "devices/platform/random_map.hpp"
#include "devices/platform/reflector_extraction.hpp"
#include "devices/platform/scan_obstacles.hpp"
#include "devices/platform/svg.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <random>

using namespace labseq::platform;
using labseq::ActionStatus;
using labseq::Result;
using Clock = std::chrono::steady_clock;

namespace {

double usSince(Clock::time_point t0) { return std::chrono::duration<double, std::micro>(Clock::now() - t0).count(); }

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

void benchEkf() {
  std::vector<Vec2> lm;
  for (int i = 0; i < 20; ++i) lm.emplace_back(4 + 3.5 * std::cos(2 * M_PI * (i + 0.5) / 20), 3 + 2.5 * std::sin(2 * M_PI * (i + 0.5) / 20));
  Ekf base;
  const Pose2 truth{4.0, 3.0, 0.0};  // no reflector in the scanners' blind spots at the sides
  base.reset(truth, 0.01, 0.005, lm);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  // 20 reflectors in view: every landmark through whichever scanner faces it.
  std::vector<Detection> det;
  for (const Vec2& f : lm)
    for (int k = 0; k < 2; ++k) {
      const ScannerMount& m = base.config().scanners[k];
      const double c = std::cos(truth.phi), s = std::sin(truth.phi);
      const Vec2 d = f - Vec2(truth.x + c * m.x - s * m.y, truth.y + s * m.x + c * m.y);
      const double b = wrapAngle(std::atan2(d.y(), d.x()) - truth.phi - m.theta);
      if (std::abs(b) <= M_PI / 2) det.push_back({d.norm() + 0.004 * n(rng), b + 0.002 * n(rng), static_cast<uint8_t>(k)});
    }
  std::vector<double> update, predict;
  int accepted = 0;
  for (int i = 0; i < 3000; ++i) {
    Ekf ekf = base;
    auto t0 = Clock::now();
    accepted = ekf.updateReflectors(det.data(), static_cast<int>(det.size()));
    benchmark::ClobberMemory();
    update.push_back(usSince(t0));
    t0 = Clock::now();
    ekf.predict(0.01);
    ekf.updateWheels(1.0, 1.1);
    ekf.updateGyro(0.02);
    benchmark::ClobberMemory();
    predict.push_back(usSince(t0));
    benchmark::DoNotOptimize(ekf.pose().x);
  }
  std::printf("FIGURE ekf_update_20_reflectors: median %.1f us (p95 %.1f us), %d of %zu detections associated, %d states\n",
              quantile(update, 0.5), quantile(update, 0.95), accepted, det.size(), base.states());
  std::printf("FIGURE ekf_predict_wheels_gyro: median %.1f us\n", quantile(predict, 0.5));
}

void benchPlanner() {
  std::mt19937 rng(9);
  const auto polys = randomConvexPolygons(rng, 50, 20.0, 0.3, 0.9);
  const std::vector<std::string> names(polys.size(), "p");
  PlannerOptions opt;
  opt.maxArcStep = 45 * M_PI / 180;
  std::vector<double> build;
  Planner pl = Planner::build(polys, names, 0.3, opt);
  for (int i = 0; i < 30; ++i) {
    const auto t0 = Clock::now();
    pl = Planner::build(polys, names, 0.3, opt);
    build.push_back(usSince(t0));
  }
  size_t expandedVertices = 0;
  for (const Polygon& p : pl.expanded()) expandedVertices += p.size();
  std::uniform_real_distribution<double> u(0, 20);
  std::vector<double> query;
  double length = 0;
  int failed = 0;
  while (query.size() < 2000) {
    const Vec2 s(u(rng), u(rng)), g(u(rng), u(rng));
    if (!pl.pointFree(s) || !pl.pointFree(g)) continue;
    const auto t0 = Clock::now();
    auto path = pl.plan(s, g);
    query.push_back(usSince(t0));
    if (path) length += path->length;
    else ++failed;
  }
  std::printf("FIGURE planner_build_50_polygons: median %.2f ms (%zu expanded vertices, %zu graph vertices, %zu tangent edges)\n",
              quantile(build, 0.5) / 1e3, expandedVertices, pl.vertices().size(), pl.edges().size());
  std::printf("FIGURE planner_query_50_polygons: median %.1f us, p95 %.1f us (2000 queries, mean length %.2f m, %d unreachable)\n",
              quantile(query, 0.5), quantile(query, 0.95), length / (2000 - failed), failed);
}

void benchLabPlanner(const Map& map) {
  std::vector<double> build, query;
  for (int i = 0; i < 30; ++i) {
    const auto t0 = Clock::now();
    const Planner pl = Planner::build(map);
    build.push_back(usSince(t0));
    benchmark::DoNotOptimize(pl.vertices().size());
  }
  const Planner pl = Planner::build(map);
  for (const Station& a : map.stations())
    for (const Station& b : map.stations()) {
      const auto t0 = Clock::now();
      auto path = pl.plan(a.pose.position(), b.pose.position());
      query.push_back(usSince(t0));
      benchmark::DoNotOptimize(path.ok());
    }
  std::printf("FIGURE planner_lab_map: build median %.2f ms (%zu graph vertices, %zu edges), station-to-station query median %.1f us\n",
              quantile(build, 0.5) / 1e3, pl.vertices().size(), pl.edges().size(), quantile(query, 0.5));
}

void benchMissions(const Map& map, const char* svg) {
  SimConfig sc;
  sc.seed = 77;
  DryRun dr(map, sc);
  dr.place(map.station("charger")->pose);
  dr.step(0.01);
  std::mt19937 rng(123);
  std::uniform_real_distribution<double> ux(0.5, 7.5), uy(0.5, 5.5), ua(-M_PI, M_PI);
  std::vector<double> pos, head, rep, stepUs;
  double simTime = 0;
  long steps = 0;
  const auto tAll = Clock::now();
  while (pos.size() < 100) {
    const Pose2 goal{ux(rng), uy(rng), ua(rng)};
    if (!dr.platform.planner().pointFree(goal.position()) || !dr.platform.startMoveTo(goal)) continue;
    ActionStatus st = ActionStatus::Running;
    while (st == ActionStatus::Running) {
      const auto t0 = Clock::now();
      st = dr.step(0.01);
      stepUs.push_back(usSince(t0));
      ++steps;
    }
    if (st != ActionStatus::Succeeded) {
      std::printf("mission failed: %s\n", dr.platform.failure());
      continue;
    }
    const Deviation t = dr.trueDeviation(), r = dr.platform.deviation();
    pos.push_back(std::hypot(t.dx, t.dy));
    head.push_back(std::abs(t.dphi));
    rep.push_back(std::hypot(r.dx - t.dx, r.dy - t.dy));
  }
  const double wall = usSince(tAll) / 1e6;
  simTime = dr.platform.time();
  std::printf("FIGURE accuracy_100_missions: stop position error p95 %.2f mm (max %.2f), heading error p95 %.3f deg (max %.3f), "
              "reported-vs-true deviation p95 %.2f mm\n",
              quantile(pos, 0.95) * 1e3, quantile(pos, 1.0) * 1e3, quantile(head, 0.95) * 180 / M_PI,
              quantile(head, 1.0) * 180 / M_PI, quantile(rep, 0.95) * 1e3);
  std::printf("FIGURE control_step (sim incl. ray-cast scans + CAN + EKF + scan processing + controller, 100 Hz, scans 40 Hz): median %.1f us, mean %.1f us, "
              "%ld steps = %.0f s simulated in %.2f s wall\n",
              quantile(stepUs, 0.5), std::accumulate(stepUs.begin(), stepUs.end(), 0.0) / static_cast<double>(steps), steps,
              simTime, wall);

  // A lab dry run: 20 station-to-station moves from the charger; the picture (like the paper's
  // Fig. 3) shows the move with the most path vertices.
  std::vector<std::string> order;
  for (int i = 0; i < 20; ++i) order.push_back(map.stations()[static_cast<size_t>((i * 4 + 3) % map.stations().size())].name);
  SvgScene scene;
  scene.map = &map;
  scene.planner = &dr.platform.planner();
  scene.paths.emplace_back();
  if (dr.platform.startMove("charger")) dr.run(0.01, 120);
  const auto t0 = Clock::now();
  const double sim0 = dr.platform.time();
  int ok = 0;
  for (const std::string& name : order) {
    if (!dr.platform.startMove(name)) continue;
    std::vector<Pose2> truth, estimate;
    ok += dr.run(0.01, 120, &truth, &estimate) == ActionStatus::Succeeded;
    if (dr.platform.path().points.size() > scene.paths[0].points.size()) {
      scene.paths[0] = dr.platform.path();
      scene.truth = std::move(truth);
      scene.estimate = std::move(estimate);
    }
  }
  std::printf("FIGURE lab_dry_run_20_moves: %d/20 succeeded, %.0f s simulated in %.2f s wall (trajectories recorded)\n", ok,
              dr.platform.time() - sim0, usSince(t0) / 1e6);
  if (svg) {
    const Result<> s = writeSvg(svg, scene);
    std::printf("%s %s\n", s ? "wrote" : "could not write", svg);
  }
}

// One 541-beam scan of lab.map from the middle of the lab (front scanner): the simulation's
// ray-cast, and the robot's reflector extraction and obstacle update on it.
void benchScans(const Map& map) {
  const SimConfig sc;
  ScanScene scene(map, sc.scene);
  SimScanner scanner(scene, sc.scanners[0], sc.scanner, 11);
  ScanObstacles obstacles(map);
  const Pose2 at{3.0, 4.2, 0.0};
  std::vector<double> cast, extract, update;
  std::array<Detection, 64> det{};
  int found = 0;
  for (int i = 0; i < 3000; ++i) {
    auto t0 = Clock::now();
    scanner.capture({at.x, at.y, at.phi + 1e-9 * i}, 0.04 * i);  // a new pose each scan: a full cast (bench_scan: standing still)
    benchmark::ClobberMemory();
    cast.push_back(usSince(t0));
    t0 = Clock::now();
    found = extractReflectors(scanner.latest(), 0, ReflectorShape{}, det.data(), static_cast<int>(det.size()));
    benchmark::ClobberMemory();
    extract.push_back(usSince(t0));
    t0 = Clock::now();
    obstacles.update(0, scanner.latest(), sc.scanners[0], at);
    benchmark::ClobberMemory();
    update.push_back(usSince(t0));
  }
  std::printf("FIGURE reflector_extraction_541_beams: median %.2f us (p95 %.2f us), %d reflectors in the scan\n", quantile(extract, 0.5),
              quantile(extract, 0.95), found);
  std::printf("FIGURE scan_obstacle_update_541_beams: median %.2f us; simulated ray-cast of the scan (%zu wall segments, %zu circles): "
              "median %.1f us (a new pose every scan)\n",
              quantile(update, 0.5), scene.segments().size(), scene.circles().size(), quantile(cast, 0.5));
}

// Stop error at the lab's stations: 5 runs (seeds) of 4 tours through every station of lab.map,
// the true position and heading error of each stop.
void benchStations(const Map& map) {
  std::vector<double> pos, head;
  int failed = 0;
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    SimConfig sc;
    sc.seed = 300 + seed;
    DryRun dr(map, sc);
    dr.place(map.station("charger")->pose);
    dr.step(0.01);
    for (int tour = 0; tour < 4; ++tour)
      for (size_t i = 0; i < map.stations().size(); ++i) {
        const Station& s = map.stations()[(i * 5 + static_cast<size_t>(tour) + seed) % map.stations().size()];
        if (!dr.platform.startMove(s.name)) continue;
        if (dr.run(0.01, 120) != ActionStatus::Succeeded) {
          std::printf("move to %s failed: %s\n", s.name.c_str(), dr.platform.failure());
          ++failed;
          continue;
        }
        const Deviation t = dr.trueDeviation();
        pos.push_back(std::hypot(t.dx, t.dy));
        head.push_back(std::abs(t.dphi));
      }
  }
  std::printf("FIGURE station_stop_error (%zu stops at the %zu stations of lab.map, %d failed): position p95 %.2f mm (max %.2f), "
              "heading p95 %.3f deg (max %.3f)\n",
              pos.size(), map.stations().size(), failed, quantile(pos, 0.95) * 1e3, quantile(pos, 1.0) * 1e3,
              quantile(head, 0.95) * 180 / M_PI, quantile(head, 1.0) * 180 / M_PI);
}

}  // namespace

int main(int argc, char** argv) {
  const char* svg = nullptr;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--svg") == 0) svg = argv[i + 1];
  auto map = Map::load("scripts/lab.map");
  if (!map) {
    std::fprintf(stderr, "%s\n", map.error().message.c_str());
    return 1;
  }
  benchEkf();
  benchPlanner();
  benchLabPlanner(*map);
  benchScans(*map);
  benchStations(*map);
  benchMissions(*map, svg);
  return 0;
}
