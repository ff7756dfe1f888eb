// Arm engine figures: IK latency / success over random reachable poses, control step cost,
// and the jitter of the 1 kHz realtime thread. Prints its figures explicitly (median, p99...),
// then runs the Google Benchmark micro-benchmarks.
#include "devices/arm/controller.hpp"
#include "devices/arm/ik.hpp"
#include "devices/arm/realtime_loop.hpp"
#include "devices/arm/sim_backend.hpp"
#include "devices/arm/transform.hpp"

#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace labseq;
using namespace labseq::arm;
using labseq::ActionStatus;
using Clock = std::chrono::steady_clock;

namespace {

Joints randomQ(const ArmModel& m, std::mt19937& rng) {
  Joints q;
  for (int i = 0; i < kDof; ++i) q[i] = std::uniform_real_distribution<>(m.qMin[i], m.qMax[i])(rng);
  return q;
}

double percentile(std::vector<double>& v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

void ikFigures(int n) {
  const ArmModel m = pa10Model();
  const IkSolver ik(m);
  std::mt19937 rng(2026);
  std::vector<Eigen::Isometry3d> targets;
  for (int i = 0; i < n; ++i) targets.push_back(forward(m, randomQ(m, rng)));
  std::vector<double> us;
  us.reserve(n);
  int ok = 0, inLimits = 0, fallback = 0;
  for (const auto& t : targets) {
    Joints sol;
    const auto t0 = Clock::now();
    const IkResult r = ik.solve(t, m.park, sol);
    const auto t1 = Clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    const Vector6 e = poseError(forward(m, sol), t);
    const bool within = e.head<3>().norm() <= 1e-4 && e.tail<3>().norm() <= 0.01 * 3.14159265358979 / 180;
    ok += (r.ok && within) ? 1 : 0;
    inLimits += jointLimitMargin(m, sol).margin >= 0 ? 1 : 0;
    fallback += r.usedFallback ? 1 : 0;
  }
  const double med = percentile(us, 0.5), p99 = percentile(us, 0.99), mx = us.back();
  std::printf("IK  poses=%d  seed=park(fixed)  tol=0.1mm/0.01deg\n", n);
  std::printf("IK  median=%.2f us  p99=%.2f us  max=%.2f us  success=%.2f%%  in-limits=%.2f%%  fallback=%.2f%%\n",
              med, p99, mx, 100.0 * ok / n, 100.0 * inLimits / n, 100.0 * fallback / n);
}

Joints workQ() {
  Joints q;
  q << 0, 0.5, 0, 1.5, 0, 1.1, 0;
  return q;
}

Eigen::Isometry3d shifted(const ArmController& c, double dx, double dy, double dz) {
  Eigen::Isometry3d t = c.tcp();
  t.translation() += Eigen::Vector3d(dx, dy, dz);
  return t;
}

// One controller step = trajectory sample + differential IK + force control + sim arm + sim FTS.
void stepFigures() {
  const ArmModel m = pa10Model();
  SimWorld world;
  SimArm sim(m, world, workQ());
  ArmController arm(sim, sim.forceTorque(), sim.gripper(), m);
  world.addPlane(arm.tcp().translation() - Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d::UnitZ());
  std::vector<double> us, idleUs;  // steps with an action running / idle (holding)
  us.reserve(2'000'000);
  idleUs.reserve(2'000'000);
  long steps = 0;
  const auto run = [&](double seconds) {
    const double end = arm.time() + seconds;
    while (arm.time() < end) {
      const bool active = arm.busy();
      const auto t0 = Clock::now();
      arm.step();
      const auto t1 = Clock::now();
      (active ? us : idleUs).push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      ++steps;
    }
  };
  const auto w0 = Clock::now();
  for (int rep = 0; rep < 20; ++rep) {
    if (!arm.startMove(shifted(arm, 0.1, 0.1, 0.05)).ok()) std::abort();
    run(3);
    if (!arm.startMovej(shifted(arm, -0.1, -0.1, -0.05)).ok()) std::abort();
    run(3);
    ForceSpec f;
    f.control(kFz, -5);
    f.abortAt(kFz, 15);
    if (!arm.startFmove(f, shifted(arm, 0.0, 0.0, -0.01)).ok()) std::abort();
    run(4);
    if (!arm.startMove(shifted(arm, 0.0, 0.0, 0.05)).ok()) std::abort();
    run(3);
  }
  const double wall = std::chrono::duration<double>(Clock::now() - w0).count();
  const double med = percentile(us, 0.5), p999 = percentile(us, 0.999), mx = us.back();
  std::printf("STEP  active steps=%zu (move/movej/fmove/move, sim arm+FTS)  median=%.2f us  p99.9=%.2f us  max=%.2f us\n",
              us.size(), med, p999, mx);
  std::printf("STEP  idle (holding) steps=%zu  median=%.2f us  p99.9=%.2f us\n", idleUs.size(),
              percentile(idleUs, 0.5), percentile(idleUs, 0.999));
  std::printf("STEP  simulated %.0f s of robot time in %.2f s wall (incl. timing overhead): "
              "1.8M steps (30 min dry run) ~ %.2f s\n",
              static_cast<double>(steps) * 1e-3, wall, wall / static_cast<double>(steps) * 1.8e6);
}

// Jitter of the 1 kHz thread running a real motion loop against the simulated arm.
void jitterFigures(double seconds, int loadProcs) {
  std::vector<pid_t> kids;
  for (int i = 0; i < loadProcs; ++i) {
    const pid_t pid = fork();
    if (pid == 0) {
      volatile unsigned long x = 0;
      for (;;) x = x + 1;  // busy loop: competing load, killed below
    }
    kids.push_back(pid);
  }
  const ArmModel m = pa10Model();
  SimWorld world;
  SimArm sim(m, world, workQ());
  ArmController arm(sim, sim.forceTorque(), sim.gripper(), m);
  RealtimeLoop loop(arm);
  Joints q = arm.commanded();  // from here on only the loop thread touches the controller
  loop.start();                // prints a warning itself if SCHED_FIFO / mlockall are refused
  ArmCommand cmd;
  const auto tEnd = Clock::now() + std::chrono::duration<double>(seconds);
  ArmTelemetry tel;
  bool out = true, idle = true, seenRunning = false;
  while (Clock::now() < tEnd) {
    // Back and forth 10 cm moves, planned on this thread from telemetry, executed by the loop.
    if (idle) {
      if (arm.planner().planMove(q, forward(m, q) * Eigen::Translation3d(out ? 0.1 : -0.1, 0, 0), 1.0, cmd.motion).ok() &&
          loop.submit(cmd)) {
        out = !out;
        idle = false;
        seenRunning = false;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    while (loop.poll(tel)) {
      q = tel.q;
      // Telemetry from before the loop took the command still shows the previous result.
      seenRunning = seenRunning || tel.state == ActionStatus::Running;
      idle = seenRunning && tel.state != ActionStatus::Running;
    }
  }
  loop.stop();
  for (pid_t k : kids) {
    kill(k, SIGKILL);
    waitpid(k, nullptr, 0);
  }
  const LoopStats s = loop.stats();
  std::printf("JITTER  %.1f s at 1 kHz, %s, busy-loop load processes=%d\n", seconds,
              loop.realtime() ? "SCHED_FIFO" : "SCHED_OTHER (FIFO refused)", loadProcs);
  std::printf("JITTER  cycles=%llu  wake-up latency p50=%.1f us  p99=%.1f us  p99.9=%.1f us  max=%.1f us  "
              "max step=%.1f us  overruns=%llu\n",
              static_cast<unsigned long long>(s.cycles), s.p50LatencyUs, s.p99LatencyUs,
              s.p999LatencyUs, s.maxLatencyUs, s.maxStepUs, static_cast<unsigned long long>(s.overruns));
}

void BM_forward_jacobian(benchmark::State& st) {
  const ArmModel m = pa10Model();
  Joints q = workQ();
  Eigen::Isometry3d p;
  Jacobian j;
  for (auto _ : st) {
    forwardJacobian(m, q, p, j);
    benchmark::DoNotOptimize(j);
    q[0] += 1e-9;
  }
}
BENCHMARK(BM_forward_jacobian);

void BM_ik_from_park(benchmark::State& st) {
  const ArmModel m = pa10Model();
  const IkSolver ik(m);
  std::mt19937 rng(3);
  std::vector<Eigen::Isometry3d> t;
  for (int i = 0; i < 1024; ++i) t.push_back(forward(m, randomQ(m, rng)));
  size_t i = 0;
  Joints sol;
  for (auto _ : st) {
    benchmark::DoNotOptimize(ik.solve(t[i++ & 1023], m.park, sol));
  }
}
BENCHMARK(BM_ik_from_park);

}  // namespace

int main(int argc, char** argv) {
  int poses = 20000;
  double jitterS = 3.0;
  int load = 0;
  bool gbench = true;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--ik-poses") && i + 1 < argc) poses = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--jitter-seconds") && i + 1 < argc) jitterS = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--load") && i + 1 < argc) load = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-gbench")) gbench = false;
    else rest.push_back(argv[i]);
  }
  ikFigures(poses);
  stepFigures();
  if (jitterS > 0) jitterFigures(jitterS, load);
  if (gbench) {
    int n = static_cast<int>(rest.size());
    benchmark::Initialize(&n, rest.data());
    benchmark::RunSpecifiedBenchmarks();
  }
  return 0;
}
