#include "runtime/state/journal_writer.hpp"

namespace labseq::state {

JournalWriter::JournalWriter(Journal& journal, std::vector<Value> durable)
    : journal_(&journal), durable_(std::move(durable)), thread_([this] { run(); }) {}

JournalWriter::~JournalWriter() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void JournalWriter::submit(Batch batch) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(batch));
    ++submitted_;
  }
  wake_.notify_one();
}

void JournalWriter::waitIdle() {
  std::unique_lock lock(mutex_);
  drained_.wait(lock, [&] { return committed_.load(std::memory_order_acquire) == submitted_; });
}

std::string JournalWriter::failure() const {
  std::lock_guard lock(mutex_);
  return failure_;
}

std::vector<Value> JournalWriter::recoverableValues() const {
  std::lock_guard lock(mutex_);
  std::vector<Value> values = durable_;
  for (const auto& [start, changes] : open_)
    for (AttrIndex a : changes) values[a] = kUnknown;
  return values;
}

void JournalWriter::rebind(Journal& journal) {
  waitIdle();
  std::lock_guard lock(mutex_);
  journal_ = &journal;
}

void JournalWriter::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, and everything is written
    Batch batch = std::move(queue_.front());
    queue_.pop_front();
    Journal& journal = *journal_;
    lock.unlock();
    // After a failure the journal refuses at once, naming the first failure: no disk access.
    auto r = journal.commit(batch.records, batch.updates);
    lock.lock();
    if (r) {
      for (const SnapshotUpdate& u : batch.updates) durable_[u.attr] = u.value;
      if (batch.opens) open_[batch.opens] = std::move(batch.opensChanges);
      if (batch.closes) open_.erase(batch.closes);
    } else if (failure_.empty()) {
      failure_ = r.error().message;
      failed_.store(true, std::memory_order_release);
    }
    committed_.fetch_add(1, std::memory_order_acq_rel);
    drained_.notify_all();
  }
}

}  // namespace labseq::state
