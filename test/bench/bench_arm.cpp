// Arm engine figures: IK latency / success over random reachable poses, control step cost,
// and the jitter of the 1 kHz realtime thread. Prints its figures explicitly (median, p99...),
// then runs the Google Benchmark micro-benchmarks.
#include "arm/ik.hpp"
#include "arm/transform.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

using namespace labseq::arm;
using Clock = std::chrono::steady_clock;

namespace {

Joints random_q(const ArmModel& m, std::mt19937& rng) {
  Joints q;
  for (int i = 0; i < kDof; ++i) q[i] = std::uniform_real_distribution<>(m.q_min[i], m.q_max[i])(rng);
  return q;
}

double percentile(std::vector<double>& v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

void ik_figures(int n) {
  const ArmModel m = pa10_model();
  const IkSolver ik(m);
  std::mt19937 rng(2026);
  std::vector<Eigen::Isometry3d> targets;
  for (int i = 0; i < n; ++i) targets.push_back(forward(m, random_q(m, rng)));
  std::vector<double> us;
  us.reserve(n);
  int ok = 0, in_limits = 0, fallback = 0;
  for (const auto& t : targets) {
    Joints sol;
    const auto t0 = Clock::now();
    const IkResult r = ik.solve(t, m.park, sol);
    const auto t1 = Clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    const Vector6 e = pose_error(forward(m, sol), t);
    const bool within = e.head<3>().norm() <= 1e-4 && e.tail<3>().norm() <= 0.01 * 3.14159265358979 / 180;
    ok += (r.ok && within) ? 1 : 0;
    in_limits += joint_limit_margin(m, sol).margin >= 0 ? 1 : 0;
    fallback += r.used_fallback ? 1 : 0;
  }
  const double med = percentile(us, 0.5), p99 = percentile(us, 0.99), mx = us.back();
  std::printf("IK  poses=%d  seed=park(fixed)  tol=0.1mm/0.01deg\n", n);
  std::printf("IK  median=%.2f us  p99=%.2f us  max=%.2f us  success=%.2f%%  in-limits=%.2f%%  fallback=%.2f%%\n",
              med, p99, mx, 100.0 * ok / n, 100.0 * in_limits / n, 100.0 * fallback / n);
}

}  // namespace

int main(int argc, char** argv) {
  ik_figures(20000);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
