// Counts heap allocations made inside ArmController::step() by replacing global operator new.
#include "rig.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocs{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace labseq::arm;
using labseq::arm::test::Rig;

namespace {
long steps_allocations(Rig& r, double seconds) {
  g_allocs = 0;
  const double end = r.arm.time() + seconds;
  g_counting = true;
  while (r.arm.time() < end) r.arm.step();
  g_counting = false;
  return g_allocs.load();
}
}  // namespace

TEST_CASE("no heap allocation inside step() for every action kind") {
  Rig r;
  r.world.add_plane(r.arm.tcp().translation() - Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d::UnitZ());
  REQUIRE(r.arm.start_move(r.shifted({0.1, 0.05, 0.05})).ok());
  CHECK(steps_allocations(r, 3) == 0);
  REQUIRE(r.arm.start_circle(r.shifted({0.05, 0.05, 0}), r.shifted({0.1, 0, 0})).ok());
  CHECK(steps_allocations(r, 3) == 0);
  REQUIRE(r.arm.start_movej(r.shifted({0, -0.1, 0})).ok());
  CHECK(steps_allocations(r, 3) == 0);
  ForceSpec f;
  f.control(kFz, -5);
  f.abort_at(kFz, 15);
  REQUIRE(r.arm.start_fmove(f, r.shifted({0, 0, -0.01})).ok());
  CHECK(steps_allocations(r, 4) == 0);
  REQUIRE(r.arm.start_move(r.shifted({0, 0, 0.1})).ok());
  CHECK(steps_allocations(r, 0.3) == 0);
  r.arm.halt();
  CHECK(steps_allocations(r, 1) == 0);
  r.arm.estop();
  CHECK(steps_allocations(r, 0.1) == 0);
  CHECK(r.arm.estopped());
}
