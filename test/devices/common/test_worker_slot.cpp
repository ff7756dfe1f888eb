// WorkerSlot: one job at a time on its own thread; wait() for an owner that may block.
#include "devices/common/worker_slot.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <thread>

using labseq::ActionStatus;
using labseq::WorkerSlot;

namespace {
struct SlowJob {
  std::atomic<bool>* release = nullptr;
  int runs = 0;
  void run() {
    while (release && !release->load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ++runs;
  }
};
}  // namespace

TEST_CASE("worker slot: wait() returns at once with nothing in flight and once the job is done, without polling") {
  WorkerSlot<SlowJob> slot;
  slot.wait();  // nothing asked
  CHECK(slot.poll() == ActionStatus::Idle);
  std::atomic<bool> release{false};
  slot.job().release = &release;
  REQUIRE(slot.submit());
  std::thread releaser([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    release = true;
  });
  const auto t0 = std::chrono::steady_clock::now();
  slot.wait();
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  releaser.join();
  CHECK(slot.poll() == ActionStatus::Succeeded);  // the outputs are ready when wait() returns
  CHECK(slot.job().runs == 1);
  CHECK(waited > 0.03);
  slot.wait();  // done: at once
  // a cancelled job still running: wait() returns once the worker has finished it
  release = false;
  REQUIRE(slot.submit());
  std::this_thread::sleep_for(std::chrono::milliseconds(5));  // the worker has most likely taken it
  slot.cancel();
  std::thread late([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    release = true;
  });
  slot.wait();
  late.join();
  CHECK(slot.free());
  CHECK(slot.poll() != ActionStatus::Running);
}
