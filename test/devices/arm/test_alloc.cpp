// Counts heap allocations made inside ArmController::step() by replacing global operator new.
#include "test/devices/arm/rig.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> gAllocs{0};
std::atomic<bool> gCounting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (gCounting.load(std::memory_order_relaxed)) gAllocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace labseq;
using namespace labseq::arm;
using labseq::arm::test::Rig;

namespace {
long stepsAllocations(Rig& r, double seconds) {
  gAllocs = 0;
  const double end = r.arm.time() + seconds;
  gCounting = true;
  while (r.arm.time() < end) r.arm.step();
  gCounting = false;
  return gAllocs.load();
}
}  // namespace

TEST_CASE("no heap allocation inside step() for every action kind") {
  Rig r;
  r.world.addPlane(r.arm.tcp().translation() - Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d::UnitZ());
  REQUIRE(r.arm.startMove(r.shifted({0.1, 0.05, 0.05})).ok());
  CHECK(stepsAllocations(r, 3) == 0);
  REQUIRE(r.arm.startCircle(r.shifted({0.05, 0.05, 0}), r.shifted({0.1, 0, 0})).ok());
  CHECK(stepsAllocations(r, 3) == 0);
  REQUIRE(r.arm.startMovej(r.shifted({0, -0.1, 0})).ok());
  CHECK(stepsAllocations(r, 3) == 0);
  ForceSpec f;
  f.control(kFz, -5);
  f.abortAt(kFz, 15);
  REQUIRE(r.arm.startFmove(f, r.shifted({0, 0, -0.01})).ok());
  CHECK(stepsAllocations(r, 4) == 0);
  REQUIRE(r.arm.startMove(r.shifted({0, 0, 0.1})).ok());
  CHECK(stepsAllocations(r, 0.3) == 0);
  r.arm.halt();
  CHECK(stepsAllocations(r, 1) == 0);
  r.arm.estop();
  CHECK(stepsAllocations(r, 0.1) == 0);
  CHECK(r.arm.estopped());
}
