// The realtime loop under observers (issue 13, finding 12): SampleManagement served on the simulated
// lab at a 10 ms tick while `clients` clients poll status at `hz` each and `observers` clients
// without the lock request `journal` as fast as they can. Prints the motion ticks, the deadline
// misses among them (goal 0) and the 99.9th percentile of boundary-tick work (goal < the period).
//   bench_server_rt [clients=50] [hz=20] [observers=5] [seconds=10] [speed=20] [journal-limit=1000] [history=2000]
// The journal starts with `history` earlier sample records (a lab's journal is never fresh), so a
// journal request reads and formats `journal-limit` records.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "test/bench/served_lab.hpp"

using namespace labseq;

int main(int argc, char** argv) {
  int clients = argc > 1 ? std::atoi(argv[1]) : 50;
  double hz = argc > 2 ? std::atof(argv[2]) : 20;
  int observers = argc > 3 ? std::atoi(argv[3]) : 5;
  double seconds = argc > 4 ? std::atof(argv[4]) : 10;
  double speed = argc > 5 ? std::atof(argv[5]) : 20;
  int journalLimit = argc > 6 ? std::atoi(argv[6]) : 1000;  // records per journal request (the method allows 1..10000)
  int history = argc > 7 ? std::atoi(argv[7]) : 2000;
  const double tick = 0.01;
  std::unique_ptr<test::ServedLab> lab;
  try {
    lab = std::make_unique<test::ServedLab>("bench_rt", tick, speed, history);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_server_rt: %s\n", e.what());
    return 1;
  }
  control::Engine& engine = *lab->engine;
  test::LoadResult r = test::runLoad(engine, lab->srv->port(), lab->token, "SampleManagement", clients, hz, seconds, observers, journalLimit);
  std::printf("bench_server_rt: SampleManagement on the simulated lab, tick %.0f ms, %.0fx real time, %.1f s; %d clients x %.0f Hz status, %d journal observers (limit %d)\n",
              tick * 1e3, speed, seconds, clients, hz, observers, journalLimit);
  std::printf("  status: %zu requests, %zu answered, %zu errors, p50 %.3f ms, p99 %.3f ms, max %.3f ms\n", r.sent, r.answered, r.errors, r.p50 * 1e3,
              r.p99 * 1e3, r.max * 1e3);
  std::printf("  journal: %zu requests, %zu answered, %zu errors (%.0f/s)\n", r.journalSent, r.journalAnswered, r.journalErrors,
              static_cast<double>(r.journalAnswered) / seconds);
  std::printf("  loop (SCHED_FIFO %s): %llu motion ticks, %llu deadline misses (goal 0), motion work p99.9 <= %llu us, max %llu us\n",
              engine.realtime() ? "yes" : "no", static_cast<unsigned long long>(r.motionTicks), static_cast<unsigned long long>(r.misses),
              static_cast<unsigned long long>(r.motionP999Us), static_cast<unsigned long long>(r.maxWorkUs));
  std::printf("  %llu boundary ticks, %llu over the period, work p99.9 <= %llu us (goal < %.0f us), max %llu us\n",
              static_cast<unsigned long long>(r.boundaryTicks), static_cast<unsigned long long>(r.boundaryOverruns),
              static_cast<unsigned long long>(r.boundaryP999Us), tick * 1e6, static_cast<unsigned long long>(r.maxBoundaryWorkUs));
  lab.reset();
  return r.answered == r.sent && r.errors == 0 && r.journalErrors == 0 ? 0 : 1;
}
