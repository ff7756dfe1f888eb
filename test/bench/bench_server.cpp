// Load on labseq serve: N clients poll status at H Hz each while SampleManagement runs on the
// simulated lab (paced: one robot poll per 10 ms tick, --speed times real time). Prints the
// status latency percentiles and the loop's deadline misses.
//   bench_server [clients=50] [hz=20] [seconds=10] [speed=20]
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "test/bench/served_lab.hpp"

using namespace labseq;

int main(int argc, char** argv) {
  int clients = argc > 1 ? std::atoi(argv[1]) : 50;
  double hz = argc > 2 ? std::atof(argv[2]) : 20;
  double seconds = argc > 3 ? std::atof(argv[3]) : 10;
  double speed = argc > 4 ? std::atof(argv[4]) : 20;
  const double tick = 0.01;
  std::unique_ptr<test::ServedLab> lab;
  try {
    lab = std::make_unique<test::ServedLab>("bench", tick, speed);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_server: %s\n", e.what());
    return 1;
  }
  control::Engine& engine = *lab->engine;
  test::LoadResult r = test::runLoad(engine, lab->srv->port(), lab->token, "SampleManagement", clients, hz, seconds);
  std::printf("bench_server: %d clients x %.0f Hz status for %.1f s while SampleManagement runs on the simulated lab (tick %.0f ms, %.0fx real time)\n",
              clients, hz, seconds, tick * 1e3, speed);
  std::printf("  requests %zu, answered %zu, errors %zu\n", r.sent, r.answered, r.errors);
  std::printf("  status latency p50 %.3f ms, p99 %.3f ms, max %.3f ms\n", r.p50 * 1e3, r.p99 * 1e3, r.max * 1e3);
  std::printf("  loop (SCHED_FIFO %s): %llu motion ticks, %llu deadline misses, max motion-tick work %llu us (budget %.0f us)\n",
              engine.realtime() ? "yes" : "no", static_cast<unsigned long long>(r.motionTicks), static_cast<unsigned long long>(r.misses),
              static_cast<unsigned long long>(r.maxWorkUs), tick * 1e6);
  std::printf("  %llu statement-boundary ticks (a command ended and the next began: its planning or vision look, journal commits), %llu over the period, max %llu us\n",
              static_cast<unsigned long long>(r.boundaryTicks), static_cast<unsigned long long>(r.boundaryOverruns),
              static_cast<unsigned long long>(r.maxBoundaryWorkUs));
  lab.reset();
  return r.answered == r.sent && r.errors == 0 ? 0 : 1;
}
