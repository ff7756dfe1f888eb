// bench_lab: the dry run's speed and robustness (docs/lab.md, "Figures").
//   1. The full SampleManagement dry run: wall time against simulated duration (target >= 300x on one core).
//   2. N dry runs (default 100) with every device moved by hand at random within the paper's
//      bounds (up to 1 cm and 5 deg) and different sensor noise: all must succeed; the arm's
//      smallest distance to its joint limits per run (min and 5th percentile over the runs), the
//      paper's Fig. 13 safety margin.
// Usage: bench_lab [N]   (run from the source directory: it reads scripts/)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "devices/lab/world.hpp"

using namespace labseq::lab;

namespace {

bool once(const LabOptions& o, RunResult& r, double& margin, std::string& err) {
  World w(o);
  if (!w.load(err)) return false;
  r = w.run("SampleManagement");
  margin = w.robot().minJointMargin();
  if (!r.ok) err = r.error + " at " + r.where;
  return r.ok;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 100;
  const double deg = 180.0 / M_PI;
  // 1. speed
  std::vector<double> ratios, walls;
  double sim = 0;
  for (int i = 0; i < 3; ++i) {
    RunResult r;
    double m = 0;
    std::string err;
    if (!once({}, r, m, err)) {
      std::printf("FAILED: %s\n", err.c_str());
      return 1;
    }
    sim = r.simSeconds;
    walls.push_back(r.wallSeconds);
    ratios.push_back(r.simSeconds / r.wallSeconds);
  }
  std::sort(walls.begin(), walls.end());
  std::printf("full dry run: simulated %.1f s, wall %.3f s (median of 3): %.0fx faster than real time on one core (target >= 300x, issue 17)\n", sim, walls[1],
              sim / walls[1]);
  // 2. displaced devices
  const char* devices[] = {"sampler", "pipette", "centrifuge", "cedex", "scanner", "storage", "cedexstorage", "barcodestorage", "freezer"};
  std::vector<double> margins;
  int ok = 0;
  double wall = 0, simTotal = 0;
  for (int i = 0; i < n; ++i) {
    LabOptions o;
    o.seed = 1000 + static_cast<uint64_t>(i);
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> u(-1, 1);
    for (const char* d : devices) {
      const double r = 0.010 * std::sqrt(0.5 * (u(rng) + 1)), a = M_PI * u(rng);
      o.moved.push_back({d, r * std::cos(a), r * std::sin(a), 5.0 / deg * u(rng)});
    }
    RunResult res;
    double m = 0;
    std::string err;
    if (once(o, res, m, err)) {
      ++ok;
      margins.push_back(m);
    } else {
      std::printf("run %d FAILED: %s\n", i, err.c_str());
    }
    wall += res.wallSeconds;
    simTotal += res.simSeconds;
  }
  std::sort(margins.begin(), margins.end());
  const double p5 = margins.empty() ? 0 : margins[static_cast<std::size_t>(0.05 * static_cast<double>(margins.size() - 1))];
  std::printf("%d dry runs with every device moved by up to 1 cm / 5 deg: %d succeeded; arm joint-limit margin min %.2f deg, p5 %.2f deg, "
              "median %.2f deg; %.0f s simulated in %.1f s wall\n",
              n, ok, margins.empty() ? 0 : margins.front() * deg, p5 * deg, margins.empty() ? 0 : margins[margins.size() / 2] * deg, simTotal,
              wall);
  return ok == n ? 0 : 1;
}
