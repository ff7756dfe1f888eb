// The one SPSC ring (devices/common/spsc_ring.hpp), as the arm's realtime loop and the server's
// event queue use it.
#include "devices/common/spsc_ring.hpp"

#include <doctest/doctest.h>

#include <string>
#include <thread>

using labseq::SpscRing;

TEST_CASE("SPSC ring: FIFO across two threads, bounded") {
  SpscRing<int, 4> q;
  CHECK(q.push(1));
  CHECK(q.push(2));
  CHECK(q.push(3));
  CHECK(q.push(4));
  CHECK_FALSE(q.push(5));
  int v = 0;
  CHECK(q.pop(v));
  CHECK(v == 1);
  SpscRing<long, 64> ring;
  constexpr long kN = 200000;
  std::thread producer([&] {
    for (long i = 0; i < kN;)
      if (ring.push(i)) ++i;
  });
  long expect = 0, got = 0;
  bool ordered = true;
  while (expect < kN) {
    if (ring.pop(got)) {
      ordered = ordered && got == expect;
      ++expect;
    }
  }
  producer.join();
  CHECK(ordered);
}

TEST_CASE("SPSC ring: every item arrives once, in order") {
  SpscRing<int, 64> spsc;
  std::thread prod([&] {
    for (int i = 0; i < 100000; ++i)
      while (!spsc.push(int(i))) std::this_thread::yield();
  });
  long long expect = 0, got = 0;
  for (int i = 0; i < 100000; ++i) {
    int v;
    while (!spsc.pop(v)) std::this_thread::yield();
    CHECK_MESSAGE(v == i, "out of order");
    expect += i;
    got += v;
  }
  prod.join();
  CHECK(got == expect);
}

TEST_CASE("SPSC ring: moves values that own memory, copies const ones") {
  SpscRing<std::string, 2> ring;
  const std::string kept = "kept";
  CHECK(ring.push(kept));
  CHECK(ring.push(std::string(40, 'x')));
  CHECK_FALSE(ring.push(std::string("full")));
  CHECK(kept == "kept");
  CHECK(ring.sizeApprox() == 2);
  std::string out;
  CHECK(ring.pop(out));
  CHECK(out == "kept");
  CHECK(ring.pop(out));
  CHECK(out == std::string(40, 'x'));
  CHECK_FALSE(ring.pop(out));
  CHECK(ring.sizeApprox() == 0);
}
