// The durable journal: an SQLite file in WAL mode, synchronous=FULL, one transaction per event.
// It never creates a journal over an existing file and never writes to a file it has not verified.
#pragma once

#include <filesystem>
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

// Write: one writer per journal, enforced by an flock on "<path>.lock".
// ReadOnly: for listing the history while a writer runs; never creates, locks or writes.
enum class Access { Write, ReadOnly };
// Refuse: a journal written for another attribute set is an error (SchemaMismatch).
// Migrate (writers only, on the operator's request): rewrite the stored schema in one transaction;
// added attributes get their initial value, removed ones are dropped, a current value that left its
// domain becomes unknown; each journaled as a `change`, plus one `migrated` record listing everything.
enum class SchemaChange { Refuse, Migrate };

class Journal {
 public:
  // Opens the existing journal `path`; it never creates one (a journal that vanished must not come
  // back as the initial state). Errors: NotFound (no file at `path`), Io (cannot access/open), Corrupt
  // (not SQLite, not a labseq journal, integrity_check fails, newer format), SchemaMismatch (attribute
  // set differs; lists every difference), InUse (another writer holds the lock).
  static Result<Journal> open(const std::filesystem::path& path, const Schema& schema, Access access = Access::Write,
                              SchemaChange change = SchemaChange::Refuse);
  // Creates a new journal (atomically: built aside, then linked into place) and opens it for writing.
  // Invalid if anything exists at `path`: an existing file is never replaced.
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

  // One durable transaction: assigns seq and time to every record, inserts them and applies the
  // snapshot updates. Returns only after COMMIT (and its fsync) returned. After an I/O failure the
  // journal refuses further commits: reopen it.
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
