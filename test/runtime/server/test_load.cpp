// A bounded load run: 50 clients poll status at 20 Hz while a function runs; every request is
// answered and the loop misses no deadline (the figure-printing run is test/bench/bench_server.cpp).
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>

#include "test/runtime/server/fixture.hpp"
#include "test/runtime/server/load.hpp"

using namespace labseq::test;

namespace {
// Under AddressSanitizer the code runs several times slower and the 10 ms period is no longer the
// product's deadline: a rare tick over it is tolerated there, and a slower answer when other tests
// run beside it (p99 53 ms once in a clean-clone CI run, 2-5 ms alone); the figures are bench_server's.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kInstrumented = true;
#else
constexpr bool kInstrumented = false;
#endif
}  // namespace

TEST_CASE("load: 50 clients polling status at 20 Hz while a function runs") {
  Rig rig("load", 0.01);
  INFO("loop thread SCHED_FIFO: ", rig.engine->realtime());
  rig.robot.ticks = 100;  // 5 motions x 100 ticks of 10 ms: about 5 s, longer than the run
  LoadResult res = runLoad(*rig.engine, rig.srv->port(), rig.token, "Tour", 50, 20.0, 2.0);
  std::printf("load: %zu requests, %zu answered, %zu errors, p50 %.2f ms, p99 %.2f ms, max %.2f ms; loop %llu motion ticks, %llu misses, max work %llu us; "
              "%llu boundary ticks, %llu over 10 ms, max %llu us\n",
              res.sent, res.answered, res.errors, res.p50 * 1e3, res.p99 * 1e3, res.max * 1e3, static_cast<unsigned long long>(res.motionTicks),
              static_cast<unsigned long long>(res.misses), static_cast<unsigned long long>(res.maxWorkUs), static_cast<unsigned long long>(res.boundaryTicks),
              static_cast<unsigned long long>(res.boundaryOverruns), static_cast<unsigned long long>(res.maxBoundaryWorkUs));
  CHECK(res.sent >= 50 * 20 * 2 * 8 / 10);  // at least 80 % of the nominal rate was offered
  CHECK(res.answered == res.sent);
  CHECK(res.errors == 0);
  CHECK(res.motionTicks > 50);
  if (kInstrumented)
    CHECK(res.misses * 20 <= res.motionTicks);  // at most 5 %
  else
    CHECK(res.misses == 0);
  CHECK(res.p99 < (kInstrumented ? 0.25 : 0.05));
}
