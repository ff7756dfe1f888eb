// The simulated laser scan's cost: ns per 541-beam scan of lab.map along a drive through the lab
// (the pose changes every scan, as in the dry run's drives) and standing still (the kept cast
// plus fresh noise), for the indexed cast and the brute-force reference (every beam against
// every segment and disc), interleaved scan by scan. Run from the repository root (it loads
// scripts/lab.map):
//   build/test/devices/platform/bench_scan [scans]
#include "devices/platform/map.hpp"
#include "devices/platform/scan_scene.hpp"
#include "devices/platform/sim.hpp"
#include "devices/platform/sim_scanner.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

using namespace labseq::platform;
using Clock = std::chrono::steady_clock;

namespace {

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

struct Variant {
  const char* name;
  SimScanner scanner;
  std::vector<double> moving, standing;  // ns per scan
};

}  // namespace

int main(int argc, char** argv) {
  const int scans = argc > 1 ? std::max(10, std::atoi(argv[1])) : 4000;
  auto map = Map::load("scripts/lab.map");
  if (!map) {
    std::fprintf(stderr, "bench_scan: %s (run from the repository root)\n", map.error().message.c_str());
    return 1;
  }
  const SimConfig sc;
  ScanScene scene(*map, sc.scene);
  auto config = [&](SimScannerConfig::Cast cast) {
    SimScannerConfig c = sc.scanner;
    c.cast = cast;
    return c;
  };
  Variant v[] = {{"indexed", SimScanner(scene, sc.scanners[0], config(SimScannerConfig::Cast::Indexed), 11), {}, {}},
                 {"brute force", SimScanner(scene, sc.scanners[0], config(SimScannerConfig::Cast::BruteForce), 11), {}, {}}};
  // A drive along the lab's long axis and back, turning slowly: a new pose every 25 ms at 0.5 m/s.
  auto poseAt = [&](int i) {
    const double s = 0.0125 * (i % 400);  // m along the way, 5 m
    return Pose2{2.0 + s, 3.0 + 0.1 * std::sin(s), 0.05 * s};
  };
  for (int i = 0; i < scans; ++i)
    for (Variant& x : v) {
      const Pose2 at = poseAt(i);
      auto t0 = Clock::now();
      x.scanner.capture(at, 0.025 * i);
      benchmark::ClobberMemory();
      x.moving.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count());
    }
  const Pose2 still{3.0, 4.2, 0.0};  // the bench_platform pose: the middle of the lab
  for (Variant& x : v) x.scanner.capture(still, 0);
  for (int i = 0; i < scans; ++i)
    for (Variant& x : v) {
      auto t0 = Clock::now();
      x.scanner.capture(still, 0.025 * (i + 1));
      benchmark::ClobberMemory();
      x.standing.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count());
    }
  // both variants drew the same noise on the same geometry: their last scans are the same
  const bool differ = std::memcmp(v[0].scanner.latest().ranges.data(), v[1].scanner.latest().ranges.data(), sizeof(float) * 541) != 0;
  std::printf("simulated 541-beam scan of lab.map (%zu wall segments, %zu circles), %d scans each, interleaved:\n", scene.segments().size(),
              scene.circles().size(), scans);
  for (Variant& x : v)
    std::printf("FIGURE scan_%s: driving (new pose every scan) median %.0f ns p95 %.0f ns; standing (kept cast + fresh noise) median %.0f ns "
                "p95 %.0f ns; %llu casts\n",
                x.name[0] == 'i' ? "indexed" : "brute_force", quantile(x.moving, 0.5), quantile(x.moving, 0.95), quantile(x.standing, 0.5),
                quantile(x.standing, 0.95), static_cast<unsigned long long>(x.scanner.casts()));
  std::printf("ratio brute force / indexed, driving: %.1fx (medians); the two scans %s\n", quantile(v[1].moving, 0.5) / quantile(v[0].moving, 0.5),
              differ ? "DIFFER" : "are the same to the bit");
  return differ ? 1 : 0;
}
