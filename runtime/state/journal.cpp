#include "runtime/state/journal.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>

#include "runtime/state/file_lock.hpp"
#include "runtime/state/journal_format.hpp"
#include "runtime/state/sqlite.hpp"
#include "runtime/state/watermark.hpp"

namespace labseq::state {
namespace {

constexpr const char* kColumns =
    "seq, time_ns, kind, invocation, function, arguments, required, changes, outcome, attribute, "
    "old_value, new_value, who, message, key, value";

Error journalError(ErrorCode code, const std::filesystem::path& path, const std::string& why) {
  return Error{code, "journal " + path.string() + ": " + why};
}

// Maps sqlite's primary result code to ours: a file that cannot be parsed is `Corrupt`.
ErrorCode classify(int rc) {
  switch (rc & 0xff) {
    case SQLITE_NOTADB:
    case SQLITE_CORRUPT:
      return ErrorCode::Corrupt;
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return ErrorCode::InUse;
    default:
      return ErrorCode::Io;
  }
}

std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Record readRecord(const sql::Statement& st) {
  Record r;
  r.seq = st.columnInt(0);
  r.timeNs = st.columnInt(1);
  r.kind = parseKind(st.columnString(2)).value_or(RecordKind::Sample);
  r.invocation = st.columnInt(3);
  r.function = st.columnString(4);
  r.arguments = st.columnString(5);
  r.required = st.columnString(6);
  r.changes = st.columnString(7);
  r.outcome = parseOutcome(st.columnString(8));
  r.attribute = st.columnString(9);
  r.oldValue = st.columnText(10);
  r.newValue = st.columnText(11);
  r.who = st.columnString(12);
  r.message = st.columnString(13);
  r.key = st.columnString(14);
  r.value = st.columnString(15);
  return r;
}

void bindRecord(sql::Statement& st, const Record& r) {
  st.bind(1, r.seq);
  st.bind(2, r.timeNs);
  st.bind(3, to_string(r.kind));
  if (r.invocation) st.bind(4, r.invocation);
  st.bind(5, r.function);
  st.bind(6, r.arguments);
  st.bind(7, r.required);
  st.bind(8, r.changes);
  if (r.outcome) st.bind(9, to_string(*r.outcome));
  st.bind(10, r.attribute);
  const bool hasValues = r.kind == RecordKind::Change || r.kind == RecordKind::Override;
  if (hasValues) {
    st.bindOptional(11, r.oldValue);
    st.bindOptional(12, r.newValue);
  }
  st.bind(13, r.who);
  st.bind(14, r.message);
  st.bind(15, r.key);
  st.bind(16, r.value);
}

void logToStderr(const std::string& line) { std::cerr << "labseq: " << line << std::endl; }

// The file a journal path names: symbolic links resolved once, so every name of the journal
// finds the same lock, -wal and watermark. NotFound if nothing (or a dangling link) is there.
Result<std::filesystem::path> resolve(const std::filesystem::path& path) {
  char buf[PATH_MAX];
  if (::realpath(path.c_str(), buf)) return std::filesystem::path(buf);
  if (errno == ENOENT) {
    std::string hint;
    if (::access(Watermark::pathFor(path).c_str(), F_OK) == 0)
      hint = " (its watermark " + Watermark::pathFor(path).string() + " is still there: the journal was deleted or moved)";
    return Error{ErrorCode::NotFound, "no journal at " + path.string() + hint + ": create one with labseq state init"};
  }
  return journalError(ErrorCode::Io, path, std::string("cannot access: ") + std::strerror(errno));
}

}  // namespace

struct Journal::Impl {
  std::filesystem::path path;  // as given, for messages
  std::filesystem::path file;  // the resolved file
  Schema schema;
  bool readOnly = false;
  FileLock lock;  // released last, after the connection is closed
  Watermark watermark;
  sql::Db db;  // declared before the statements: they are finalized first
  sql::Statement begin, commit, rollback, maxSeq, insertEvent, updateSnapshot, selectSnapshot,
      selectOpen, selectHistory, selectSeq;
  Seq lastSeq = 0;
  std::string failed;  // set after a failed write: the journal stops writing
  std::map<std::string, StoredAttribute> stored;  // the attribute schema found in the file
  std::string differences;                        // stored vs. given schema; migrated if non-empty
  std::string loss;                               // committed records found missing at open
  bool resetMark = false;  // an accepted loss: the next mark replaces both slots (its seq may be lower)
  std::function<void(const std::string&)> log = logToStderr;

  // Stops the journal: this and every later commit fail with `e`, logged once.
  Error stop(Error e) {
    if (failed.empty()) {
      failed = e.message;
      log(e.message + "; the journal refuses further writes");
    }
    return e;
  }

  Error error(const std::string& why) const {
    const int rc = sqlite3_extended_errcode(db.get());
    return journalError(classify(rc), path, why + ": " + db.lastError());
  }

  std::optional<Error> prepare(sql::Statement& st, const char* text) {
    auto p = sql::Statement::prepare(db, text);
    if (!p) return error("cannot prepare statement");
    st = std::move(*p);
    return std::nullopt;
  }

  // A single-value PRAGMA read. This is the first access, so a file that is not SQLite fails here.
  Result<std::string> pragma(const char* text) {
    auto st = sql::Statement::prepare(db, text);
    if (!st) return error(std::string("cannot read (") + text + ")");
    const int rc = st->step();
    if (rc != SQLITE_ROW) return error(std::string("cannot read (") + text + ")");
    return st->columnString(0);
  }

  std::optional<Error> verify(SchemaChange change) {
    auto app = pragma("PRAGMA application_id");
    if (!app) return app.error();
    if (std::stoll(*app) != kJournalAppId)
      return journalError(ErrorCode::Corrupt, path,
                           "is an SQLite database but not a labseq journal (application_id " + *app +
                               "); it is left untouched");
    auto version = pragma("PRAGMA user_version");
    if (!version) return version.error();
    if (std::stoi(*version) != kJournalFormat)
      return journalError(ErrorCode::Corrupt, path,
                           "journal format " + *version + ", this build reads format " +
                               std::to_string(kJournalFormat));
    if (auto e = checkIntegrity()) return e;
    return checkSchema(change);
  }

  std::optional<Error> checkIntegrity() {
    auto st = sql::Statement::prepare(db, "PRAGMA integrity_check(10)");
    if (!st) return error("integrity check cannot run");
    std::string report;
    int rc = 0;
    while ((rc = st->step()) == SQLITE_ROW) report += (report.empty() ? "" : "; ") + st->columnString(0);
    if (rc != SQLITE_DONE) return error("integrity check failed");
    if (report != "ok")
      return journalError(ErrorCode::Corrupt, path, "PRAGMA integrity_check failed: " + report);
    return std::nullopt;
  }

  // Fills `differences`; an error only if they exist and may not be migrated.
  std::optional<Error> checkSchema(SchemaChange change) {
    auto st = sql::Statement::prepare(db, "SELECT name, domain, initial, reasonability FROM attributes");
    if (!st) return journalError(ErrorCode::Corrupt, path, "cannot read the attribute schema: " + db.lastError());
    int rc = 0;
    while ((rc = st->step()) == SQLITE_ROW)
      stored[st->columnString(0)] = {st->columnString(1), st->columnString(2), st->columnInt(3) != 0};
    if (rc != SQLITE_DONE) return error("cannot read the attribute schema");
    differences = schemaDifferences(stored, schema);
    if (differences.empty() || (change == SchemaChange::Migrate && !readOnly)) return std::nullopt;
    return journalError(ErrorCode::SchemaMismatch, path,
                         "was written for a different attribute schema (" + differences +
                             "); it is left untouched — use the matching schema, a new journal file, or migrate");
  }

  std::optional<Error> configure() {
    auto mode = pragma("PRAGMA journal_mode=WAL");
    if (!mode) return mode.error();
    if (*mode != "wal") return journalError(ErrorCode::Io, path, "cannot switch to WAL mode (got " + *mode + ")");
    if (auto e = db.exec("PRAGMA synchronous=FULL")) return journalError(ErrorCode::Io, path, *e);
    auto sync = pragma("PRAGMA synchronous");
    if (!sync) return sync.error();
    if (*sync != "2") return journalError(ErrorCode::Io, path, "synchronous is " + *sync + ", expected FULL (2)");
    return std::nullopt;
  }

  std::optional<Error> prepareAll() {
    const std::string insert = std::string("INSERT INTO events(") + kColumns +
                               ") VALUES(?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16)";
    const std::string open = std::string("SELECT ") + kColumns +
                             " FROM events s WHERE kind='start' AND NOT EXISTS "
                             "(SELECT 1 FROM events e WHERE e.invocation=s.seq AND e.kind='end') ORDER BY seq";
    const std::string hist = std::string("SELECT ") + kColumns +
                             " FROM events WHERE time_ns>=?1 AND time_ns<=?2 AND (?3 IS NULL OR kind=?3)"
                             " ORDER BY seq DESC LIMIT ?4";
    const std::string bySeq = std::string("SELECT ") + kColumns + " FROM events WHERE seq=?1";
    for (auto [st, text] : {std::pair{&begin, "BEGIN IMMEDIATE"}, {&commit, "COMMIT"}, {&rollback, "ROLLBACK"},
                            {&selectSeq, bySeq.c_str()},
                            {&maxSeq, "SELECT coalesce(max(seq), 0) FROM events"},
                            {&insertEvent, insert.c_str()},
                            {&updateSnapshot, "UPDATE snapshot SET value=?2 WHERE attribute=?1"},
                            {&selectSnapshot, "SELECT attribute, value FROM snapshot"},
                            {&selectOpen, open.c_str()}, {&selectHistory, hist.c_str()}})
      if (auto e = prepare(*st, text)) return e;
    if (maxSeq.step() != SQLITE_ROW) return error("cannot read the last sequence number");
    lastSeq = maxSeq.columnInt(0);
    maxSeq.reset();
    return std::nullopt;
  }

  Error abortTransaction(const std::string& why) {
    Error e = error(why);
    rollback.step();
    rollback.reset();
    return stop(std::move(e));
  }

  Result<std::optional<Record>> recordAt(Seq seq) {
    selectSeq.bind(1, seq);
    const int rc = selectSeq.step();
    std::optional<Record> r;
    if (rc == SQLITE_ROW) r = readRecord(selectSeq);
    selectSeq.reset();
    if (rc != SQLITE_ROW && rc != SQLITE_DONE) return error("cannot read record " + std::to_string(seq));
    return r;
  }

  // Compares the watermark with the journal; fills `loss` with what is missing.
  std::optional<Error> checkWatermark(bool present) {
    const std::string wm = Watermark::pathFor(file).string();
    if (!present) {
      loss = "the watermark " + wm + " is missing, so whether committed records were lost cannot be checked";
      return std::nullopt;
    }
    auto mark = watermark.read();
    if (!mark) return journalError(ErrorCode::Io, path, mark.error().message);
    if (!*mark) {
      loss = "the watermark " + wm + " is damaged (no valid entry)";
      return std::nullopt;
    }
    const Mark m = **mark;
    // Read the end of the journal after the mark: a reader beside a live writer may have seen the
    // journal before a commit whose mark it has now read (the mark is written after the commit).
    const int rc = maxSeq.step();
    if (rc == SQLITE_ROW) lastSeq = maxSeq.columnInt(0);
    maxSeq.reset();
    if (rc != SQLITE_ROW) return error("cannot read the last sequence number");
    if (m.seq > lastSeq) {
      const std::string missing = m.seq == lastSeq + 1 ? "record " + std::to_string(m.seq) + " is missing"
                                                       : "records " + std::to_string(lastSeq + 1) + ".." +
                                                             std::to_string(m.seq) + " are missing";
      loss = missing + ": the watermark says seq " + std::to_string(m.seq) + " was committed, the journal ends at seq " +
             std::to_string(lastSeq) + " (its -wal file was damaged, truncated or deleted, or the file was replaced by an older copy)";
      return std::nullopt;
    }
    auto r = recordAt(m.seq);
    if (!r) return r.error();
    if (!*r || recordHash(**r) != m.hash)
      loss = "record " + std::to_string(m.seq) + " is not the one that was committed (the watermark's hash differs): the journal was altered or replaced";
    return std::nullopt;
  }

  // Makes the watermark name the journal's last record (after creation, migration, an accepted loss).
  std::optional<Error> markLast() {
    auto r = recordAt(lastSeq);
    if (!r) return r.error();
    if (!*r) return journalError(ErrorCode::Corrupt, path, "has no record " + std::to_string(lastSeq));
    if (auto w = watermark.write({lastSeq, recordHash(**r)}); !w) return journalError(ErrorCode::Io, path, w.error().message);
    return std::nullopt;
  }
};

Result<Journal> Journal::open(const std::filesystem::path& path, const Schema& schema, Access access,
                              SchemaChange change, Loss lossPolicy) {
  const bool readOnly = access == Access::ReadOnly;
  auto resolved = resolve(path);
  if (!resolved) return resolved.error();
  const std::filesystem::path file = *resolved;
  struct stat st {};
  if (::lstat(file.c_str(), &st) != 0)
    return journalError(ErrorCode::Io, path, std::string("cannot access: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) return journalError(ErrorCode::Io, path, "is not a regular file");
  // Probe access ourselves: sqlite reports EACCES only as "unable to open database file". The lock's
  // descriptor stays open until the connection is closed: closing any descriptor of the file would
  // drop this process's POSIX (sqlite) locks on it.
  if (::faccessat(AT_FDCWD, file.c_str(), readOnly ? R_OK : R_OK | W_OK, AT_EACCESS) != 0)
    return journalError(ErrorCode::Io, path,
                         std::string(readOnly ? "cannot open for reading: " : "cannot open for reading and writing: ") +
                             std::strerror(errno));
  FileLock lock;
  if (!readOnly) {
    auto l = FileLock::acquire(file, "journal " + path.string());
    if (!l) return l.error();
    lock = std::move(*l);
    if (::stat(file.c_str(), &st) != 0) return journalError(ErrorCode::Io, path, std::string("cannot access: ") + std::strerror(errno));
  }
  // SQLite finds the -wal by name: a second name of the same file would get a -wal of its own.
  if (st.st_nlink > 1)
    return journalError(ErrorCode::Invalid, path,
                         "has " + std::to_string(st.st_nlink) +
                             " hard links: a journal must have one name (a second name would get its own -wal file "
                             "and split the history); remove the extra links (a symbolic link is fine)");
  // A rollback journal beside it would be replayed into the file on first read: not ours, don't touch.
  if (std::filesystem::exists(file.string() + "-journal"))
    return journalError(ErrorCode::Corrupt, path, "has a rollback journal (-journal) beside it: not a labseq journal");
  const bool accept = !readOnly && lossPolicy == Loss::Accept;
  auto mark = Watermark::open(Watermark::pathFor(file), !readOnly, accept);
  if (!mark && mark.error().code != ErrorCode::NotFound) return journalError(ErrorCode::Io, path, mark.error().message);

  sqlite3* raw = nullptr;
  const int flags = (readOnly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE) | SQLITE_OPEN_NOMUTEX | SQLITE_OPEN_NOFOLLOW;
  const int rc = sqlite3_open_v2(file.c_str(), &raw, flags, nullptr);
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->file = file;
  impl->schema = schema;
  impl->readOnly = readOnly;
  impl->lock = std::move(lock);
  if (mark) impl->watermark = std::move(*mark);
  impl->db = sql::Db(raw);
  if (rc != SQLITE_OK) return impl->error("cannot open");
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, 5000);
  // A reader, and a writer that refuses the journal, leave the files as they found them: no
  // checkpoint (and no -wal deletion) at close. Only an accepted writer checkpoints.
  sqlite3_db_config(raw, SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, 1, nullptr);
  if (auto e = impl->verify(change)) return *e;
  if (!readOnly)
    if (auto e = impl->configure()) return *e;
  if (auto e = impl->prepareAll()) return *e;
  if (auto e = impl->checkWatermark(mark.ok())) return *e;
  if (!impl->loss.empty() && !readOnly && !accept)
    return journalError(ErrorCode::Corrupt, path,
                         "committed records were lost: " + impl->loss +
                             ". Nothing was changed. After checking the lab, an operator continues from what the journal "
                             "holds with `labseq state accept-loss --reason ...` (journaled; every attribute becomes "
                             "unknown), or restores the journal and its -wal from a backup");
  if (!impl->differences.empty()) {
    if (auto e = migrateSchema(impl->db, impl->stored, schema, impl->differences))
      return journalError(ErrorCode::Io, path, "schema migration failed, nothing changed: " + *e);
    if (auto e = impl->prepareAll()) return *e;  // lastSeq moved on
    if (auto e = impl->markLast()) return *e;
  }
  if (!readOnly) sqlite3_db_config(raw, SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, 0, nullptr);
  impl->resetMark = accept && !impl->loss.empty();
  return Journal(std::move(impl));
}

Result<Journal> Journal::create(const std::filesystem::path& path, const Schema& schema) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0)
    return journalError(ErrorCode::Invalid, path, "already exists; it is left untouched (open it, or choose another path)");
  if (auto e = createJournal(path, schema)) return *e;
  return open(path, schema, Access::Write);
}

Journal::Journal(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Journal::Journal(Journal&&) noexcept = default;
Journal& Journal::operator=(Journal&&) noexcept = default;
Journal::~Journal() = default;

const std::filesystem::path& Journal::path() const { return impl_->path; }
const Schema& Journal::schema() const { return impl_->schema; }
Seq Journal::lastSeq() const { return impl_->lastSeq; }
const std::string& Journal::migrated() const { return impl_->differences; }
const std::string& Journal::loss() const { return impl_->loss; }
void Journal::setLog(std::function<void(const std::string&)> log) { impl_->log = std::move(log); }

Result<Seq> Journal::commit(std::span<Record> records, std::span<const SnapshotUpdate> updates) {
  Impl& j = *impl_;
  if (j.readOnly) return journalError(ErrorCode::Invalid, j.path, "was opened read-only");
  if (!j.failed.empty())
    return journalError(ErrorCode::Io, j.path, "refusing to write after an earlier failure (" + j.failed + "); reopen it");
  if (auto why = j.lock.moved(j.file)) return j.stop(journalError(ErrorCode::Io, j.path, *why + "; nothing was written"));
  const int rc = j.begin.step();
  j.begin.reset();
  if (rc != SQLITE_DONE) return j.error("cannot begin a transaction");
  const int maxRc = j.maxSeq.step();
  const Seq onDisk = j.maxSeq.columnInt(0);
  j.maxSeq.reset();
  if (maxRc != SQLITE_ROW) return j.abortTransaction("cannot read the last sequence number");
  if (onDisk != j.lastSeq) {
    j.rollback.step();
    j.rollback.reset();
    return journalError(ErrorCode::InUse, j.path,
                         "was written by another process (last seq " + std::to_string(onDisk) + ", expected " +
                             std::to_string(j.lastSeq) + "); reopen it");
  }
  Seq seq = j.lastSeq;
  const std::int64_t t = nowNs();
  for (Record& r : records) {
    r.seq = ++seq;
    if (r.timeNs == 0) r.timeNs = t;
    bindRecord(j.insertEvent, r);
    const int irc = j.insertEvent.step();
    j.insertEvent.reset();
    if (irc != SQLITE_DONE) return j.abortTransaction("cannot append a record");
  }
  for (const SnapshotUpdate& u : updates) {
    j.updateSnapshot.bind(1, std::string_view(j.schema.attribute(u.attr).name));
    if (u.value != kUnknown) j.updateSnapshot.bind(2, j.schema.valueName(u.attr, u.value));
    const int urc = j.updateSnapshot.step();
    j.updateSnapshot.reset();
    if (urc != SQLITE_DONE) return j.abortTransaction("cannot update the snapshot");
  }
  const int crc = j.commit.step();
  j.commit.reset();
  if (crc != SQLITE_DONE) return j.abortTransaction("commit failed");
  j.lastSeq = seq;
  if (auto why = j.lock.moved(j.file))
    return j.stop(journalError(ErrorCode::Io, j.path, *why + "; records " + std::to_string(j.lastSeq - static_cast<Seq>(records.size()) + 1) +
                                                          ".." + std::to_string(seq) + " went into the vanished file"));
  // The commit stands; a watermark that cannot follow stops further writes (it may lag, never lead).
  // It is fdatasync'ed at an execution's end, an override and an accepted loss; in between it is in
  // the page cache, which a process crash does not lose (a power cut may leave it at the last end).
  bool sync = j.resetMark;
  for (const Record& r : records)
    sync = sync || r.kind == RecordKind::End || r.kind == RecordKind::Override || r.kind == RecordKind::Loss;
  for (int slots = j.resetMark ? 2 : 1; slots > 0 && !records.empty(); --slots)
    if (auto w = j.watermark.write({seq, recordHash(records.back())}, sync); !w) {
      j.stop(journalError(ErrorCode::Io, j.path, "record " + std::to_string(seq) + " is committed, but " + w.error().message));
      break;
    }
  j.resetMark = false;
  return seq;
}

Result<std::vector<Value>> Journal::loadSnapshot() const {
  Impl& j = *impl_;
  std::vector<Value> values(j.schema.size(), kUnknown);
  std::vector<bool> seen(j.schema.size(), false);
  int rc = 0;
  while ((rc = j.selectSnapshot.step()) == SQLITE_ROW) {
    auto a = j.schema.findAttribute(j.selectSnapshot.columnString(0));
    const auto v = j.selectSnapshot.columnText(1);
    if (!a) continue;  // schema equality was verified at open; a stray row is harmless
    seen[*a] = true;
    if (!v) continue;
    auto idx = j.schema.findValue(*a, *v);
    if (!idx) {
      j.selectSnapshot.reset();
      return journalError(ErrorCode::Corrupt, j.path, "snapshot: " + idx.error().message);
    }
    values[*a] = *idx;
  }
  j.selectSnapshot.reset();
  if (rc != SQLITE_DONE) return j.error("cannot read the snapshot");
  for (std::size_t i = 0; i < seen.size(); ++i)
    if (!seen[i])
      return journalError(ErrorCode::Corrupt, j.path,
                           "snapshot has no row for attribute '" + j.schema.attribute(static_cast<AttrIndex>(i)).name + "'");
  return values;
}

Result<std::vector<Record>> Journal::openInvocations() const {
  Impl& j = *impl_;
  std::vector<Record> out;
  int rc = 0;
  while ((rc = j.selectOpen.step()) == SQLITE_ROW) out.push_back(readRecord(j.selectOpen));
  j.selectOpen.reset();
  if (rc != SQLITE_DONE) return j.error("cannot list open invocations");
  return out;
}

Result<std::vector<Record>> Journal::history(const HistoryFilter& filter) const {
  Impl& j = *impl_;
  j.selectHistory.bind(1, filter.fromNs);
  j.selectHistory.bind(2, filter.toNs);
  if (filter.kind) j.selectHistory.bind(3, to_string(*filter.kind));
  j.selectHistory.bind(4, filter.limit);
  std::vector<Record> out;
  int rc = 0;
  while ((rc = j.selectHistory.step()) == SQLITE_ROW) out.push_back(readRecord(j.selectHistory));
  j.selectHistory.reset();
  if (rc != SQLITE_DONE) return j.error("cannot read the history");
  return std::vector<Record>(out.rbegin(), out.rend());
}

}  // namespace labseq::state
