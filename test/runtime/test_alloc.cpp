// Zero heap allocations while a function runs: operator new/delete are replaced for this whole
// executable by counting versions; the count must not move across invoke()+run()+resume()+abort()
// once the program is loaded.
#include <atomic>
#include <cstdlib>
#include <new>

#include "test/runtime/vm_fixture.hpp"

namespace {
std::atomic<long> gAllocations{0};
}

void* operator new(std::size_t n) {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return operator new(n, std::nothrow); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

using namespace labseq;
using namespace labseq::test;
using vm::RunState;

namespace {
int events = 0;
void countEvents(void*, const vm::Event&) { ++events; }
}  // namespace

TEST_CASE("the counting operator new counts") {
  long before = gAllocations.load();
  auto* p = new int(5);
  asm volatile("" : : "g"(p) : "memory");  // keeps the pair from being elided
  delete p;
  CHECK(gAllocations.load() == before + 1);
}

TEST_CASE("no heap allocation during invoke, run, resume, abort and failures") {
  rec.reset();
  auto program = compile(
      "attribute holding in {a, b, c} = a\n"
      "trsf t = 0 0 0 0 0 0\ntrsf small = 0 0 1mm 0 0 0\ntrsf a = 1m 0 0 0 0 90deg\n"
      "device dev0\nend\ndevice dev1\n  frame top 0 0 100mm 0 0 0\nend\n"
      "function Hit(d: length)\n  num d\nend\n"
      "function Set(x: trsf, d: length, at: device)\n  setz x d\n  dev at\n  pose at * at.top * x\n"
      "  callif TRANS x < 1m Hit d\nend\n"
      "function Work(n: number)\n  checkstate REQUIRES holding=a CHANGES holding=b\n  newtrsf loc 0 0 1mm 0 0 0\n"
      "  settrsf t a\n  multtrsf t loc\n  call Set loc 10mm dev1\n  call Set t 20mm dev1\n  poll n\n"
      "  noop3 0.5 12mm label\n  pose dev1.top * inv(small)\nend\n"
      "function Failing\n  checkstate REQUIRES holding=b CHANGES holding=c\n  failing\nend\n");
  TestHost host;
  TestGate gate;
  vm::Vm machine(testTable(), host, &gate);
  machine.setObserver(countEvents, nullptr);
  vm::ErrorText why;
  REQUIRE(machine.load(program, why));
  uint32_t work = fn(*program, "Work"), failing = fn(*program, "Failing"), set = fn(*program, "Set");
  vm::Value args[1] = {vm::Value{3, 0}};
  vm::Value setArgs[3] = {vm::Value{0, 0}, vm::Value{0.5, 0}, vm::Value{0, 1}};

  // Warm up once (lazy statics in the test builtins, doctest's own bookkeeping).
  REQUIRE(machine.invoke(work, args));
  RunState first = machine.run();
  INFO(machine.error());
  REQUIRE(first == RunState::Suspended);
  while (machine.resume() == RunState::Suspended) {}
  REQUIRE(machine.state() == RunState::Finished);

  int finished = 0, aborted = 0, failed = 0, suspended = 0;
  long before = gAllocations.load();
  for (int i = 0; i < 100; ++i) {
    gate.state[0] = 0;
    if (!machine.invoke(work, args)) break;
    if (machine.run() == RunState::Suspended) ++suspended;
    if (i % 3 == 0) {
      machine.resume();
      machine.abort("operator stop");
      if (machine.state() == RunState::Aborted) ++aborted;
    } else {
      while (machine.resume() == RunState::Suspended) {}
      if (machine.state() == RunState::Finished) ++finished;
    }
    gate.state[0] = 1;
    if (machine.invoke(failing, {}) && machine.run() == RunState::Failed) ++failed;
    gate.state[0] = 0;  // refused at CHECKSTATE
    if (machine.invoke(failing, {}) && machine.run() == RunState::Failed) ++failed;
    if (machine.invoke(set, setArgs) && machine.run() == RunState::Finished) ++finished;
  }
  long after = gAllocations.load();
  CHECK(after == before);
  CHECK(suspended == 100);
  CHECK(aborted == 34);
  CHECK(finished == 166);
  CHECK(failed == 200);
  CHECK(events > 1000);
  CHECK(rec.halted == 34);
}
