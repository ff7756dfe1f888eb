// step() must not allocate: a global allocation counter watches whole dry runs.
#include "devices/platform/can_protocol.hpp"
#include "devices/platform/dry_run.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>

namespace {
std::atomic<long> gAllocations{0};
std::atomic<bool> gCounting{false};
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
  if (gCounting.load(std::memory_order_relaxed)) gAllocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  if (gCounting.load(std::memory_order_relaxed)) gAllocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  if (gCounting.load(std::memory_order_relaxed)) gAllocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
}
#endif

using namespace labseq::platform;
using labseq::ActionStatus;

namespace {
long countWhile(auto&& body) {
  gAllocations = 0;
  gCounting = true;
  body();
  gCounting = false;
  return gAllocations.load();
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
  cfg.obstacleTimeout = 1.0;
  DryRun dr(*map, {}, cfg);
  dr.place(map->station("charger")->pose);
  dr.step(0.01);
  int events = 0;
  dr.platform.onObstacle([&](const ObstacleEvent&) { ++events; });

  CHECK(countWhile([] {
          int* volatile p = new int(1);  // volatile: the pair may not be elided
          delete p;
        }) == 1);  // the counter sees new
  CHECK(countWhile([] { Eigen::MatrixXd m(9, 9); m.setZero(); }) == 1);    // and Eigen's heap


  REQUIRE(dr.platform.startMove("centrifuge"));
  CHECK(countWhile([&] { CHECK(dr.run(0.01, 120) == ActionStatus::Succeeded); }) == 0);

  REQUIRE(dr.platform.startMove("fridge"));
  const int id = dr.sim.addObstacle({4.0, 3.9}, 0.3);  // right in front of the robot
  CHECK(countWhile([&] { CHECK(dr.run(0.01, 30) == ActionStatus::Failed); }) == 0);
  CHECK(events == 1);
  dr.sim.removeObstacle(id);

  REQUIRE(dr.platform.startMove("fridge"));
  for (int i = 0; i < 100; ++i) dr.step(0.01);
  dr.bus.mute(can::kGyro, true);
  CHECK(countWhile([&] { CHECK(dr.run(0.01, 5) == ActionStatus::Failed); }) == 0);
}
