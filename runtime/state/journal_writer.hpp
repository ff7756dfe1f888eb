// The journal's own thread: commits handed over by the state machine are written (and fsynced)
// there, in order, so that the thread that hands them over never waits for a disk.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "runtime/state/journal.hpp"

namespace labseq::state {

// One transaction, as Journal::commit takes it, and the invocations it opens (their start: the
// attributes their CHANGES name) and closes (their end).
struct Batch {
  std::vector<Record> records;
  std::vector<SnapshotUpdate> updates;
  Seq opens = 0;
  std::vector<AttrIndex> opensChanges;
  Seq closes = 0;
};

class JournalWriter {
 public:
  // `durable` is the attribute values the journal holds now; the writer keeps it current.
  JournalWriter(Journal& journal, std::vector<Value> durable);
  ~JournalWriter();  // writes what is queued, then stops
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;

  // Queues one transaction. A short lock to hand it over; never waits for the disk.
  void submit(Batch batch);
  // Every submitted transaction is committed (or the journal failed).
  bool idle() const { return committed_.load(std::memory_order_acquire) == submitted_; }
  // Blocks until idle(); for tools, tests, reads of the journal and shutdown.
  void waitIdle();
  // The first commit that failed (the journal then refuses every later one), or empty.
  bool failed() const { return failed_.load(std::memory_order_acquire); }
  std::string failure() const;
  // The values as the journal holds them: the last committed transaction's, with the CHANGES of
  // every invocation it holds open (a start, no end) unknown, as a restart would recover them.
  std::vector<Value> recoverableValues() const;
  // The journal moved with its state machine (a move of the machine while idle).
  void rebind(Journal& journal);

 private:
  void run();

  Journal* journal_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, drained_;
  std::deque<Batch> queue_;
  std::vector<Value> durable_;
  std::map<Seq, std::vector<AttrIndex>> open_;  // invocations the journal holds open
  std::string failure_;
  uint64_t submitted_ = 0;  // the submitting thread's count
  std::atomic<uint64_t> committed_{0};
  std::atomic<bool> failed_{false};
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace labseq::state
