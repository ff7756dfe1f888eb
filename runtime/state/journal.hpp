// The durable journal: an SQLite file in WAL mode, synchronous=FULL, one transaction per event.
// It never creates a journal over an existing file and never writes to a file it has not verified.
#pragma once

#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "devices/common/result.hpp"
#include "runtime/state/record.hpp"
#include "runtime/state/schema.hpp"

namespace labseq::state {

inline constexpr int kJournalFormat = 1;  // PRAGMA user_version
inline constexpr int kJournalAppId = 0x4C425351;  // PRAGMA application_id, "LBSQ"

struct HistoryFilter {
  std::int64_t fromNs = std::numeric_limits<std::int64_t>::min();  // inclusive
  std::int64_t toNs = std::numeric_limits<std::int64_t>::max();    // inclusive
  std::optional<RecordKind> kind;
  std::int64_t limit = 100;  // the latest `limit` matching records, oldest first; negative = all
};

struct SnapshotUpdate {
  AttrIndex attr;
  Value value;
};

// Write: one writer per journal, enforced by an flock on the journal file itself (its inode).
// ReadOnly: for reading while a writer runs, or after a crash; never creates, locks, writes,
// recovers or checkpoints, so the next writer finds the journal exactly as the crash left it.
enum class Access { Write, ReadOnly };
// Refuse: a writer refuses a journal that lost committed records (see Watermark); a reader opens
// it and reports the loss in loss(). Accept (writers, on the operator's request): open it anyway,
// to journal the operator's decision (StateMachine::acceptLoss).
enum class Loss { Refuse, Accept };
// Refuse: a journal written for another attribute set is an error (SchemaMismatch).
// Migrate (writers only, on the operator's request): rewrite the stored schema in one transaction;
// added attributes get their initial value, removed ones are dropped, a current value that left its
// domain becomes unknown; each journaled as a `change`, plus one `migrated` record listing everything.
enum class SchemaChange { Refuse, Migrate };

class Journal {
 public:
  // Opens the existing journal `path`; it never creates one (a journal that vanished must not come
  // back as the initial state). A symbolic link is resolved once: the journal is the file it names,
  // and its -wal, -shm and .watermark are beside that file. Errors: NotFound (no file at `path`),
  // Io (cannot access/open), Invalid (the file has several hard links), Corrupt (not SQLite, not a
  // labseq journal, integrity_check fails, newer format, or committed records were lost: the
  // watermark is ahead of the journal, differs, or is missing), SchemaMismatch (attribute set
  // differs; lists every difference), InUse (another writer holds the lock).
  static Result<Journal> open(const std::filesystem::path& path, const Schema& schema, Access access = Access::Write,
                              SchemaChange change = SchemaChange::Refuse, Loss loss = Loss::Refuse);
  // Creates a new journal (atomically: built aside, then linked into place) and its watermark, and
  // opens it for writing. Invalid if anything exists at `path` (an existing file is never replaced),
  // or if a watermark there records the history of an earlier journal at this path.
  static Result<Journal> create(const std::filesystem::path& path, const Schema& schema);

  Journal(Journal&&) noexcept;
  Journal& operator=(Journal&&) noexcept;
  ~Journal();

  const std::filesystem::path& path() const;
  const Schema& schema() const;
  Seq lastSeq() const;
  Seq nextSeq() const { return lastSeq() + 1; }
  // The schema differences migrated at open ("; "-separated), empty if none.
  const std::string& migrated() const;
  // What committed records were lost, as found at open (readers and Loss::Accept), empty if none.
  const std::string& loss() const;
  // Where write failures are logged (one line each, when the journal stops writing); stderr by default.
  void setLog(std::function<void(const std::string&)> log);

  // One durable transaction: assigns seq (and time, where a record has none) to every record, inserts them and applies the
  // snapshot updates. Returns only after COMMIT (and its fsync) returned; then the watermark is
  // written. Before and after the transaction it checks that the path still names the file it
  // opened. Any failure (ErrorCode::Io: disk full, I/O error, the journal deleted or replaced) is
  // logged and stops the journal: every later commit is refused with the first failure; reopen it.
  Result<Seq> commit(std::span<Record> records, std::span<const SnapshotUpdate> updates);

  // The committed attribute values (kUnknown where unknown), in schema order.
  Result<std::vector<Value>> loadSnapshot() const;
  // Start rows that have no end row (their process died mid-function), oldest first.
  Result<std::vector<Record>> openInvocations() const;
  Result<std::vector<Record>> history(const HistoryFilter& filter) const;

 private:
  struct Impl;
  explicit Journal(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace labseq::state
