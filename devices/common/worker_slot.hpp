#pragma once
// One job at a time on a worker thread of its own, handed over through one atomic: the owner's
// thread (the server's realtime loop) submits, polls and cancels without allocating, locking or
// blocking; only the worker waits. The job is a preallocated object with `void run()` that holds
// its inputs and outputs: the owner writes the inputs while free() is true, the worker runs it,
// and the owner reads the outputs once poll() says Succeeded (until the next submit). An owner
// that may block (the dry run's own loop, never a realtime one) can wait() for the job instead of
// polling.
// The vision look worker and the arm's planning worker are built on it.
#include <atomic>
#include <thread>

#include "devices/common/action_status.hpp"

namespace labseq {

template <class Job>
class WorkerSlot {
 public:
  WorkerSlot() : thread_([this] { serve(); }) {}
  WorkerSlot(const WorkerSlot&) = delete;
  WorkerSlot& operator=(const WorkerSlot&) = delete;
  ~WorkerSlot() {
    quit_.store(true, std::memory_order_release);
    state_.store(kQuit, std::memory_order_release);
    state_.notify_one();
    thread_.join();
  }

  // The job's inputs may be written only while free(); its outputs read only after Succeeded.
  Job& job() { return job_; }
  const Job& job() const { return job_; }

  // Nothing in flight: no job, or a finished one whose outputs are still readable.
  bool free() const {
    const int s = state_.load(std::memory_order_acquire);
    return s == kIdle || s == kDone;
  }
  // Hands job() over to the worker; false (nothing happens) while a job is in flight.
  bool submit() {
    if (!free()) return false;
    state_.store(kPending, std::memory_order_release);
    state_.notify_one();
    return true;
  }
  // Idle: nothing asked (or cancelled); Running: the worker has it; Succeeded: outputs ready.
  ActionStatus poll() const {
    switch (state_.load(std::memory_order_acquire)) {
      case kPending:
      case kWorking: return ActionStatus::Running;
      case kDone: return ActionStatus::Succeeded;
      default: return ActionStatus::Idle;
    }
  }
  // Blocks until no job is in flight (free()): at once when none is. Not for a realtime thread.
  void wait() const {
    for (int s = state_.load(std::memory_order_acquire); s == kPending || s == kWorking || s == kCancelled;
         s = state_.load(std::memory_order_acquire))
      state_.wait(s, std::memory_order_acquire);
  }
  // Drops the job in flight: a job not yet started never runs; a running one finishes on the
  // worker (it cannot be interrupted) and its outputs are thrown away; free() is false until then.
  void cancel() {
    int s = kPending;
    if (state_.compare_exchange_strong(s, kIdle, std::memory_order_acq_rel)) return;
    s = kWorking;
    if (state_.compare_exchange_strong(s, kCancelled, std::memory_order_acq_rel)) return;
    s = kDone;
    (void)state_.compare_exchange_strong(s, kIdle, std::memory_order_acq_rel);
  }

 private:
  enum : int { kIdle, kPending, kWorking, kDone, kCancelled, kQuit };

  void serve() {
    for (;;) {
      int s = state_.load(std::memory_order_acquire);
      if (quit_.load(std::memory_order_acquire)) return;
      if (s != kPending) {
        state_.wait(s, std::memory_order_acquire);
        continue;
      }
      if (!state_.compare_exchange_strong(s, kWorking, std::memory_order_acq_rel)) continue;  // cancelled meanwhile
      job_.run();
      s = kWorking;
      if (!state_.compare_exchange_strong(s, kDone, std::memory_order_acq_rel) && s == kCancelled)
        state_.store(kIdle, std::memory_order_release);
      state_.notify_all();  // an owner in wait(); no system call when none waits
    }
  }

  Job job_{};
  std::atomic<int> state_{kIdle};
  std::atomic<bool> quit_{false};
  std::thread thread_;  // last: starts once the members above exist
};

}  // namespace labseq
