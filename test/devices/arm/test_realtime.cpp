#include "devices/arm/realtime_loop.hpp"
#include "test/devices/arm/rig.hpp"

#include <doctest/doctest.h>

#include <chrono>
#include <string>
#include <thread>

using namespace labseq::arm;
using labseq::ActionStatus;
using labseq::arm::test::Rig;

TEST_CASE("realtime loop runs a motion at 1 kHz and honours an emergency stop") {
  Rig r;
  RealtimeLoop loop(r.arm);
  ArmCommand cmd;
  // Planning happens here, on the caller's thread; the loop only copies the motion in. (Before
  // start(): afterwards only the loop thread may touch the controller.)
  REQUIRE(r.arm.planner().planMove(r.arm.commanded(), r.shifted({0.05, 0, 0}), 1.0, cmd.motion).ok());
  loop.start();  // may warn (no SCHED_FIFO in a container); works either way
  REQUIRE(loop.submit(cmd));
  ArmTelemetry t;
  ActionStatus last = ActionStatus::Idle;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (last != ActionStatus::Succeeded && last != ActionStatus::Failed &&
         std::chrono::steady_clock::now() < deadline) {
    while (loop.poll(t)) last = t.state;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  CHECK(last == ActionStatus::Succeeded);
  // Second motion, stopped by an emergency stop from this thread.
  Eigen::Isometry3d next = forward(r.model, t.q);  // from telemetry: the loop owns the controller
  next.translation().y() += 0.1;
  REQUIRE(r.arm.planner().planMove(t.q, next, 1.0, cmd.motion).ok());
  REQUIRE(loop.submit(cmd));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  loop.estop();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  t = loop.latest();  // the ring is full by now (nobody polled for 220 cycles)
  last = t.state;
  CHECK(last == ActionStatus::Failed);
  CHECK(std::string(t.message.data()).find("emergency stop") != std::string::npos);
  loop.stop();
  CHECK(r.arm.estopped());
  CHECK(r.sim.brakesEngaged());
  const LoopStats s = loop.stats();
  MESSAGE("cycles " << s.cycles << ", overruns " << s.overruns << ", p99 latency " << s.p99LatencyUs << " us");
  CHECK(s.cycles > 300);
}

TEST_CASE("triple buffer: the reader always sees the latest complete value") {
  TripleBuffer<std::array<long, 8>> tb;
  CHECK(tb.read()[0] == 0);
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (long i = 1; i <= 200000; ++i) {
      std::array<long, 8> v;
      v.fill(i);
      tb.write(v);
    }
    done = true;
  });
  long prev = 0;
  bool consistent = true, monotonic = true;
  while (!done) {
    const auto v = tb.read();
    for (long x : v) consistent = consistent && x == v[0];
    monotonic = monotonic && v[0] >= prev;
    prev = v[0];
  }
  writer.join();
  CHECK(consistent);
  CHECK(monotonic);
  CHECK(tb.read()[0] == 200000);
}
