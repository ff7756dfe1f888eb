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

TEST_CASE("load: journal observers flooding the journal method while a function runs do not reach the loop") {
  Rig rig("load-journal", 0.01);
  INFO("loop thread SCHED_FIFO: ", rig.engine->realtime());
  rig.robot.ticks = 100;
  LoadResult res = runLoad(*rig.engine, rig.srv->port(), rig.token, "Tour", 50, 20.0, 2.0, 5);
  std::printf("load+journal: %zu status answered of %zu; %zu journal requests, %zu answered, %zu errors; loop %llu motion ticks, %llu misses, "
              "max work %llu us; boundary work p99.9 <= %llu us\n",
              res.answered, res.sent, res.journalSent, res.journalAnswered, res.journalErrors, static_cast<unsigned long long>(res.motionTicks),
              static_cast<unsigned long long>(res.misses), static_cast<unsigned long long>(res.maxWorkUs),
              static_cast<unsigned long long>(res.boundaryP999Us));
  CHECK(res.answered == res.sent);
  CHECK(res.errors == 0);
  CHECK(res.journalAnswered > 50);  // the observers were answered throughout, not once per tick
  CHECK(res.journalAnswered == res.journalSent);
  CHECK(res.journalErrors == 0);
  CHECK(res.motionTicks > 50);
  if (kInstrumented)
    CHECK(res.misses * 20 <= res.motionTicks);
  else
    CHECK(res.misses == 0);
}

TEST_CASE("journal: answered by the network side from its own reader, even with the loop stopped") {
  Rig rig("journal-reader");
  rig.robot.ticks = 5;
  auto c = rig.client(true, true);
  json r = call(*c, "invoke", {{"function", "Tour"}});
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  int64_t id = r["result"]["execution"].get<int64_t>();
  REQUIRE(waitEnd(*c, id).is_object());
  rig.engine->stop();  // the loop thread is gone: a command to it would never be answered
  auto other = rig.client();
  json j = call(*other, "journal", {{"limit", 100}}, 3);
  REQUIRE_MESSAGE(j.contains("result"), j.dump());
  int starts = 0, ends = 0;
  for (auto& rec : j["result"]["records"]) {
    starts += rec["kind"] == "start";
    ends += rec["kind"] == "end";
  }
  CHECK(starts == 4);  // Tour's called functions, as the loop committed them
  CHECK(ends == 4);
  json samples = call(*other, "journal", {{"limit", 10}, {"kind", "sample"}}, 3)["result"]["records"];
  REQUIRE(!samples.empty());
  for (auto& rec : samples) CHECK(rec["kind"] == "sample");
  CHECK(errorCode(call(*other, "journal", {{"kind", "nonsense"}}, 3)) == labseq::server::code::kInvalidParams);
}
