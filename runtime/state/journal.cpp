#include "state/journal.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>

#include "state/file_lock.hpp"
#include "state/journal_format.hpp"
#include "state/sqlite.hpp"

namespace labseq::state {
namespace {

constexpr const char* kColumns =
    "seq, time_ns, kind, invocation, function, arguments, required, changes, outcome, attribute, "
    "old_value, new_value, who, message, key, value";

Error journal_error(ErrorCode code, const std::filesystem::path& path, const std::string& why) {
  return Error{code, "journal " + path.string() + ": " + why};
}

// Maps sqlite's primary result code to ours: a file that cannot be parsed is `corrupt`.
ErrorCode classify(int rc) {
  switch (rc & 0xff) {
    case SQLITE_NOTADB:
    case SQLITE_CORRUPT:
      return ErrorCode::corrupt;
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return ErrorCode::in_use;
    default:
      return ErrorCode::io;
  }
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Record read_record(const sql::Statement& st) {
  Record r;
  r.seq = st.column_int(0);
  r.time_ns = st.column_int(1);
  r.kind = parse_kind(st.column_string(2)).value_or(RecordKind::sample);
  r.invocation = st.column_int(3);
  r.function = st.column_string(4);
  r.arguments = st.column_string(5);
  r.required = st.column_string(6);
  r.changes = st.column_string(7);
  r.outcome = parse_outcome(st.column_string(8));
  r.attribute = st.column_string(9);
  r.old_value = st.column_text(10);
  r.new_value = st.column_text(11);
  r.who = st.column_string(12);
  r.message = st.column_string(13);
  r.key = st.column_string(14);
  r.value = st.column_string(15);
  return r;
}

void bind_record(sql::Statement& st, const Record& r) {
  st.bind(1, r.seq);
  st.bind(2, r.time_ns);
  st.bind(3, to_string(r.kind));
  if (r.invocation) st.bind(4, r.invocation);
  st.bind(5, r.function);
  st.bind(6, r.arguments);
  st.bind(7, r.required);
  st.bind(8, r.changes);
  if (r.outcome) st.bind(9, to_string(*r.outcome));
  st.bind(10, r.attribute);
  const bool has_values = r.kind == RecordKind::change || r.kind == RecordKind::override_;
  if (has_values) {
    st.bind_optional(11, r.old_value);
    st.bind_optional(12, r.new_value);
  }
  st.bind(13, r.who);
  st.bind(14, r.message);
  st.bind(15, r.key);
  st.bind(16, r.value);
}

}  // namespace

struct Journal::Impl {
  std::filesystem::path path;
  Schema schema;
  bool read_only = false;
  FileLock lock;  // released last, after the connection is closed
  sql::Db db;  // declared before the statements: they are finalized first
  sql::Statement begin, commit, rollback, max_seq, insert_event, update_snapshot, select_snapshot,
      select_open, select_history;
  Seq last_seq = 0;
  std::string failed;  // set after an I/O failure inside a transaction
  std::map<std::string, StoredAttribute> stored;  // the attribute schema found in the file
  std::string differences;                        // stored vs. given schema; migrated if non-empty

  Error error(const std::string& why) const {
    const int rc = sqlite3_extended_errcode(db.get());
    return journal_error(classify(rc), path, why + ": " + db.last_error());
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
    return st->column_string(0);
  }

  std::optional<Error> verify(SchemaChange change) {
    auto app = pragma("PRAGMA application_id");
    if (!app) return app.error();
    if (std::stoll(*app) != kJournalAppId)
      return journal_error(ErrorCode::corrupt, path,
                           "is an SQLite database but not a labseq journal (application_id " + *app +
                               "); it is left untouched");
    auto version = pragma("PRAGMA user_version");
    if (!version) return version.error();
    if (std::stoi(*version) != kJournalFormat)
      return journal_error(ErrorCode::corrupt, path,
                           "journal format " + *version + ", this build reads format " +
                               std::to_string(kJournalFormat));
    if (auto e = check_integrity()) return e;
    return check_schema(change);
  }

  std::optional<Error> check_integrity() {
    auto st = sql::Statement::prepare(db, "PRAGMA integrity_check(10)");
    if (!st) return error("integrity check cannot run");
    std::string report;
    int rc = 0;
    while ((rc = st->step()) == SQLITE_ROW) report += (report.empty() ? "" : "; ") + st->column_string(0);
    if (rc != SQLITE_DONE) return error("integrity check failed");
    if (report != "ok")
      return journal_error(ErrorCode::corrupt, path, "PRAGMA integrity_check failed: " + report);
    return std::nullopt;
  }

  // Fills `differences`; an error only if they exist and may not be migrated.
  std::optional<Error> check_schema(SchemaChange change) {
    auto st = sql::Statement::prepare(db, "SELECT name, domain, initial, reasonability FROM attributes");
    if (!st) return journal_error(ErrorCode::corrupt, path, "cannot read the attribute schema: " + db.last_error());
    int rc = 0;
    while ((rc = st->step()) == SQLITE_ROW)
      stored[st->column_string(0)] = {st->column_string(1), st->column_string(2), st->column_int(3) != 0};
    if (rc != SQLITE_DONE) return error("cannot read the attribute schema");
    differences = schema_differences(stored, schema);
    if (differences.empty() || (change == SchemaChange::migrate && !read_only)) return std::nullopt;
    return journal_error(ErrorCode::schema_mismatch, path,
                         "was written for a different attribute schema (" + differences +
                             "); it is left untouched — use the matching schema, a new journal file, or migrate");
  }

  std::optional<Error> configure() {
    auto mode = pragma("PRAGMA journal_mode=WAL");
    if (!mode) return mode.error();
    if (*mode != "wal") return journal_error(ErrorCode::io, path, "cannot switch to WAL mode (got " + *mode + ")");
    if (auto e = db.exec("PRAGMA synchronous=FULL")) return journal_error(ErrorCode::io, path, *e);
    auto sync = pragma("PRAGMA synchronous");
    if (!sync) return sync.error();
    if (*sync != "2") return journal_error(ErrorCode::io, path, "synchronous is " + *sync + ", expected FULL (2)");
    return std::nullopt;
  }

  std::optional<Error> prepare_all() {
    const std::string insert = std::string("INSERT INTO events(") + kColumns +
                               ") VALUES(?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16)";
    const std::string open = std::string("SELECT ") + kColumns +
                             " FROM events s WHERE kind='start' AND NOT EXISTS "
                             "(SELECT 1 FROM events e WHERE e.invocation=s.seq AND e.kind='end') ORDER BY seq";
    const std::string hist = std::string("SELECT ") + kColumns +
                             " FROM events WHERE time_ns>=?1 AND time_ns<=?2 AND (?3 IS NULL OR kind=?3)"
                             " ORDER BY seq DESC LIMIT ?4";
    for (auto [st, text] : {std::pair{&begin, "BEGIN IMMEDIATE"}, {&commit, "COMMIT"}, {&rollback, "ROLLBACK"},
                            {&max_seq, "SELECT coalesce(max(seq), 0) FROM events"},
                            {&insert_event, insert.c_str()},
                            {&update_snapshot, "UPDATE snapshot SET value=?2 WHERE attribute=?1"},
                            {&select_snapshot, "SELECT attribute, value FROM snapshot"},
                            {&select_open, open.c_str()}, {&select_history, hist.c_str()}})
      if (auto e = prepare(*st, text)) return e;
    if (max_seq.step() != SQLITE_ROW) return error("cannot read the last sequence number");
    last_seq = max_seq.column_int(0);
    max_seq.reset();
    return std::nullopt;
  }

  Error abort_transaction(const std::string& why) {
    Error e = error(why);
    rollback.step();
    rollback.reset();
    failed = e.message;
    return e;
  }
};

Result<Journal> Journal::open(const std::filesystem::path& path, const Schema& schema, Access access,
                              SchemaChange change) {
  const bool read_only = access == Access::read_only;
  FileLock lock;
  if (!read_only) {
    auto l = FileLock::acquire(path.string() + ".lock", "journal " + path.string());
    if (!l) return l.error();
    lock = std::move(*l);
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno != ENOENT || read_only)
      return journal_error(ErrorCode::io, path, std::string("cannot access: ") + std::strerror(errno));
    if (auto e = create_journal(path, schema)) return *e;
  } else if (!S_ISREG(st.st_mode)) {
    return journal_error(ErrorCode::io, path, "is not a regular file");
  }
  // Probe access ourselves: sqlite reports EACCES only as "unable to open database file". Not by
  // open()+close(): closing any fd of the file would drop this process's POSIX (sqlite) locks on it.
  if (::faccessat(AT_FDCWD, path.c_str(), read_only ? R_OK : R_OK | W_OK, AT_EACCESS) != 0)
    return journal_error(ErrorCode::io, path,
                         std::string(read_only ? "cannot open for reading: " : "cannot open for reading and writing: ") +
                             std::strerror(errno));
  // A rollback journal beside it would be replayed into the file on first read: not ours, don't touch.
  if (std::filesystem::exists(path.string() + "-journal"))
    return journal_error(ErrorCode::corrupt, path, "has a rollback journal (-journal) beside it: not a labseq journal");

  sqlite3* raw = nullptr;
  const int flags = (read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE) | SQLITE_OPEN_NOMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  auto impl = std::make_unique<Impl>(
      Impl{path, schema, read_only, std::move(lock), sql::Db(raw), {}, {}, {}, {}, {}, {}, {}, {}, {}, 0, {}, {}, {}});
  if (rc != SQLITE_OK) return impl->error("cannot open");
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, 5000);
  if (auto e = impl->verify(change)) return *e;
  if (!read_only)
    if (auto e = impl->configure()) return *e;
  if (!impl->differences.empty())
    if (auto e = migrate_schema(impl->db, impl->stored, schema, impl->differences))
      return journal_error(ErrorCode::io, path, "schema migration failed, nothing changed: " + *e);
  if (auto e = impl->prepare_all()) return *e;
  return Journal(std::move(impl));
}

Journal::Journal(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Journal::Journal(Journal&&) noexcept = default;
Journal& Journal::operator=(Journal&&) noexcept = default;
Journal::~Journal() = default;

const std::filesystem::path& Journal::path() const { return impl_->path; }
const Schema& Journal::schema() const { return impl_->schema; }
Seq Journal::last_seq() const { return impl_->last_seq; }
const std::string& Journal::migrated() const { return impl_->differences; }

Result<Seq> Journal::commit(std::span<Record> records, std::span<const SnapshotUpdate> updates) {
  Impl& j = *impl_;
  if (j.read_only) return journal_error(ErrorCode::invalid, j.path, "was opened read-only");
  if (!j.failed.empty())
    return journal_error(ErrorCode::io, j.path, "refusing to write after an earlier failure (" + j.failed + "); reopen it");
  const int rc = j.begin.step();
  j.begin.reset();
  if (rc != SQLITE_DONE) return j.error("cannot begin a transaction");
  const int max_rc = j.max_seq.step();
  const Seq on_disk = j.max_seq.column_int(0);
  j.max_seq.reset();
  if (max_rc != SQLITE_ROW) return j.abort_transaction("cannot read the last sequence number");
  if (on_disk != j.last_seq) {
    j.rollback.step();
    j.rollback.reset();
    return journal_error(ErrorCode::in_use, j.path,
                         "was written by another process (last seq " + std::to_string(on_disk) + ", expected " +
                             std::to_string(j.last_seq) + "); reopen it");
  }
  Seq seq = j.last_seq;
  const std::int64_t t = now_ns();
  for (Record& r : records) {
    r.seq = ++seq;
    r.time_ns = t;
    bind_record(j.insert_event, r);
    const int irc = j.insert_event.step();
    j.insert_event.reset();
    if (irc != SQLITE_DONE) return j.abort_transaction("cannot append a record");
  }
  for (const SnapshotUpdate& u : updates) {
    j.update_snapshot.bind(1, std::string_view(j.schema.attribute(u.attr).name));
    if (u.value != kUnknown) j.update_snapshot.bind(2, j.schema.value_name(u.attr, u.value));
    const int urc = j.update_snapshot.step();
    j.update_snapshot.reset();
    if (urc != SQLITE_DONE) return j.abort_transaction("cannot update the snapshot");
  }
  const int crc = j.commit.step();
  j.commit.reset();
  if (crc != SQLITE_DONE) return j.abort_transaction("commit failed");
  j.last_seq = seq;
  return seq;
}

Result<std::vector<Value>> Journal::load_snapshot() const {
  Impl& j = *impl_;
  std::vector<Value> values(j.schema.size(), kUnknown);
  std::vector<bool> seen(j.schema.size(), false);
  int rc = 0;
  while ((rc = j.select_snapshot.step()) == SQLITE_ROW) {
    auto a = j.schema.find_attribute(j.select_snapshot.column_string(0));
    const auto v = j.select_snapshot.column_text(1);
    if (!a) continue;  // schema equality was verified at open; a stray row is harmless
    seen[*a] = true;
    if (!v) continue;
    auto idx = j.schema.find_value(*a, *v);
    if (!idx) {
      j.select_snapshot.reset();
      return journal_error(ErrorCode::corrupt, j.path, "snapshot: " + idx.error().message);
    }
    values[*a] = *idx;
  }
  j.select_snapshot.reset();
  if (rc != SQLITE_DONE) return j.error("cannot read the snapshot");
  for (std::size_t i = 0; i < seen.size(); ++i)
    if (!seen[i])
      return journal_error(ErrorCode::corrupt, j.path,
                           "snapshot has no row for attribute '" + j.schema.attribute(static_cast<AttrIndex>(i)).name + "'");
  return values;
}

Result<std::vector<Record>> Journal::open_invocations() const {
  Impl& j = *impl_;
  std::vector<Record> out;
  int rc = 0;
  while ((rc = j.select_open.step()) == SQLITE_ROW) out.push_back(read_record(j.select_open));
  j.select_open.reset();
  if (rc != SQLITE_DONE) return j.error("cannot list open invocations");
  return out;
}

Result<std::vector<Record>> Journal::history(const HistoryFilter& filter) const {
  Impl& j = *impl_;
  j.select_history.bind(1, filter.from_ns);
  j.select_history.bind(2, filter.to_ns);
  if (filter.kind) j.select_history.bind(3, to_string(*filter.kind));
  j.select_history.bind(4, filter.limit);
  std::vector<Record> out;
  int rc = 0;
  while ((rc = j.select_history.step()) == SQLITE_ROW) out.push_back(read_record(j.select_history));
  j.select_history.reset();
  if (rc != SQLITE_DONE) return j.error("cannot read the history");
  return std::vector<Record>(out.rbegin(), out.rend());
}

}  // namespace labseq::state
