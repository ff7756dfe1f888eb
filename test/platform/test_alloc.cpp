// step() must not allocate: a global allocation counter watches whole dry runs.
#include "platform/can_protocol.hpp"
#include "platform/dry_run.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
#define LABSEQ_COUNT_MALLOC 0  // AddressSanitizer owns malloc; interposing it here would break it
#else
#define LABSEQ_COUNT_MALLOC 1
// malloc itself is interposed (glibc's __libc_* do the work), so both operator new and Eigen's
// aligned_malloc are counted.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
}
#endif

using namespace labseq::platform;

namespace {
long count_while(auto&& body) {
  g_allocations = 0;
  g_counting = true;
  body();
  g_counting = false;
  return g_allocations.load();
}
}  // namespace

TEST_CASE("no allocation in step(): moves, obstacle waits, timeouts and CAN faults") {
  if (!LABSEQ_COUNT_MALLOC) {
    MESSAGE("SKIPPED: allocation counting is off under AddressSanitizer");
    return;
  }
  auto map = Map::load("scripts/lab.map");
  REQUIRE(map.ok());
  PlatformConfig cfg;
  cfg.obstacle_timeout = 1.0;
  DryRun dr(*map, {}, cfg);
  dr.place(map->station("charger")->pose);
  dr.step(0.01);
  int events = 0;
  dr.platform.on_obstacle([&](const ObstacleEvent&) { ++events; });

  CHECK(count_while([] {
          int* volatile p = new int(1);  // volatile: the pair may not be elided
          delete p;
        }) == 1);  // the counter sees new
  CHECK(count_while([] { Eigen::MatrixXd m(9, 9); m.setZero(); }) == 1);    // and Eigen's heap


  REQUIRE(dr.platform.start_move("centrifuge"));
  CHECK(count_while([&] { CHECK(dr.run(0.01, 120) == ActionStatus::Succeeded); }) == 0);

  REQUIRE(dr.platform.start_move("fridge"));
  const int id = dr.sim.add_obstacle({4.0, 3.9}, 0.3);  // right in front of the robot
  CHECK(count_while([&] { CHECK(dr.run(0.01, 30) == ActionStatus::Failed); }) == 0);
  CHECK(events == 1);
  dr.sim.remove_obstacle(id);

  REQUIRE(dr.platform.start_move("fridge"));
  for (int i = 0; i < 100; ++i) dr.step(0.01);
  dr.bus.mute(can::kGyro, true);
  CHECK(count_while([&] { CHECK(dr.run(0.01, 5) == ActionStatus::Failed); }) == 0);
}
