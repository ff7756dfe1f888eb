#include "runtime/state/journal_format.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "runtime/state/journal.hpp"
#include "runtime/state/sqlite.hpp"
#include "runtime/state/watermark.hpp"

namespace labseq::state {
namespace {

constexpr const char* kTables = R"(
CREATE TABLE attributes(position INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE, domain TEXT NOT NULL,
                        initial TEXT NOT NULL, reasonability INTEGER NOT NULL);
CREATE TABLE snapshot(attribute TEXT PRIMARY KEY, value TEXT) WITHOUT ROWID;  -- value NULL = unknown
CREATE TABLE events(seq INTEGER PRIMARY KEY, time_ns INTEGER NOT NULL, kind TEXT NOT NULL, invocation INTEGER,
                    function TEXT, arguments TEXT, required TEXT, changes TEXT, outcome TEXT, attribute TEXT,
                    old_value TEXT, new_value TEXT, who TEXT, message TEXT, key TEXT, value TEXT);
CREATE INDEX events_invocation ON events(invocation) WHERE invocation IS NOT NULL;
CREATE INDEX events_time ON events(time_ns);
)";

std::string joinDomain(const Attribute& a) {
  std::string out;
  for (std::size_t i = 0; i < a.domain.size(); ++i) out += (i ? "," : "") + a.domain[i];
  return out;
}

std::string describe(const Schema& schema) {
  std::string out;
  for (const auto& a : schema.attributes())
    out += (out.empty() ? "" : " ") + a.name + "{" + joinDomain(a) + "}=" + a.domain[a.initial] +
           (a.reasonability ? "(reasonability)" : "");
  return out;
}

std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Error createError(const std::filesystem::path& path, const std::string& why) {
  return Error{ErrorCode::Io, "journal " + path.string() + ": cannot create: " + why};
}

void removeAside(const std::string& tmp) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) ::unlink((tmp + suffix).c_str());
}

bool fsyncPath(const std::string& p, int flags) {
  const int fd = ::open(p.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

// (Re)writes the `attributes` table from `schema`.
bool writeAttributes(const sql::Db& db, const Schema& schema) {
  auto attr = sql::Statement::prepare(
      db, "INSERT INTO attributes(position, name, domain, initial, reasonability) VALUES(?1,?2,?3,?4,?5)");
  if (!attr || db.exec("DELETE FROM attributes")) return false;
  for (std::size_t i = 0; i < schema.size(); ++i) {
    const Attribute& a = schema.attribute(static_cast<AttrIndex>(i));
    attr->bind(1, static_cast<std::int64_t>(i));
    attr->bind(2, std::string_view(a.name));
    attr->bind(3, std::string_view(joinDomain(a)));
    attr->bind(4, std::string_view(a.domain[a.initial]));
    attr->bind(5, std::int64_t{a.reasonability ? 1 : 0});
    if (attr->step() != SQLITE_DONE) return false;
    attr->reset();
  }
  return true;
}

// The body of migrate_schema, inside its transaction.
bool migrateRows(const sql::Db& db, const std::map<std::string, StoredAttribute>& stored, const Schema& schema,
                  const std::string& differences) {
  auto maxSeq = sql::Statement::prepare(db, "SELECT coalesce(max(seq), 0) FROM events");
  auto readSnap = sql::Statement::prepare(db, "SELECT attribute, value FROM snapshot");
  auto setSnap = sql::Statement::prepare(db, "INSERT OR REPLACE INTO snapshot(attribute, value) VALUES(?1,?2)");
  auto dropSnap = sql::Statement::prepare(db, "DELETE FROM snapshot WHERE attribute=?1");
  auto event = sql::Statement::prepare(
      db, "INSERT INTO events(seq, time_ns, kind, attribute, old_value, new_value, message) VALUES(?1,?2,?3,?4,?5,?6,?7)");
  if (!maxSeq || !readSnap || !setSnap || !dropSnap || !event || maxSeq->step() != SQLITE_ROW) return false;
  Seq seq = maxSeq->columnInt(0);
  std::map<std::string, std::optional<std::string>> snapshot;
  while (readSnap->step() == SQLITE_ROW) snapshot[readSnap->columnString(0)] = readSnap->columnText(1);
  const std::int64_t t = nowNs();
  auto record = [&](std::string_view kind, std::string_view attr, const std::optional<std::string>& from,
                    const std::optional<std::string>& to, const std::string& why) {
    event->bind(1, ++seq);
    event->bind(2, t);
    event->bind(3, kind);
    event->bind(4, attr);
    event->bindOptional(5, from);
    event->bindOptional(6, to);
    event->bind(7, std::string_view(why));
    const bool ok = event->step() == SQLITE_DONE;
    event->reset();
    return ok;
  };
  auto set = [&](const std::string& attr, const std::optional<std::string>& v) {
    setSnap->bind(1, std::string_view(attr));
    setSnap->bindOptional(2, v);
    const bool ok = setSnap->step() == SQLITE_DONE;
    setSnap->reset();
    return ok;
  };
  if (!record("migrated", "", std::nullopt, std::nullopt, "schema migrated: " + differences)) return false;
  for (const auto& [name, old] : stored) {
    if (schema.findAttribute(name).ok()) continue;
    const auto last = snapshot[name];
    dropSnap->bind(1, std::string_view(name));
    const bool dropped = dropSnap->step() == SQLITE_DONE;
    dropSnap->reset();
    if (!dropped || !record("change", name, last, std::nullopt, "schema migration: attribute removed")) return false;
  }
  for (const auto& a : schema.attributes()) {
    const std::string initial = a.domain[a.initial];
    auto it = snapshot.find(a.name);
    if (it == snapshot.end()) {
      if (!set(a.name, initial) || !record("change", a.name, std::nullopt, initial, "schema migration: attribute added"))
        return false;
    } else if (it->second && std::find(a.domain.begin(), a.domain.end(), *it->second) == a.domain.end()) {
      if (!set(a.name, std::nullopt) ||
          !record("change", a.name, it->second, std::nullopt, "schema migration: value no longer in the domain"))
        return false;
    }
  }
  return writeAttributes(db, schema);
}

// Writes format, tables, attributes, initial snapshot and the `created` record into a fresh file;
// `created` receives that record as stored.
std::optional<std::string> initialize(const std::string& file, const Schema& schema, Record& created) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(file.c_str(), &raw, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOFOLLOW, nullptr);
  sql::Db db(raw);
  if (rc != SQLITE_OK) return db.lastError();
  // synchronous=OFF is safe here: the file is invisible until create_journal fsyncs and links it.
  const std::string pragmas = "PRAGMA journal_mode=WAL; PRAGMA synchronous=OFF; BEGIN; PRAGMA application_id=" +
                              std::to_string(kJournalAppId) + "; PRAGMA user_version=" +
                              std::to_string(kJournalFormat) + ";";
  if (auto e = db.exec(pragmas.c_str())) return e;
  if (auto e = db.exec(kTables)) return e;
  auto snap = sql::Statement::prepare(db, "INSERT INTO snapshot(attribute, value) VALUES(?1,?2)");
  auto insert = sql::Statement::prepare(
      db, "INSERT INTO events(seq, time_ns, kind, message) VALUES(1, ?2, 'created', ?1)");
  if (!snap || !insert) return db.lastError();
  if (!writeAttributes(db, schema)) return db.lastError();
  for (const auto& a : schema.attributes()) {
    snap->bind(1, std::string_view(a.name));
    snap->bind(2, std::string_view(a.domain[a.initial]));
    if (snap->step() != SQLITE_DONE) return db.lastError();
    snap->reset();
  }
  created = Record{};
  created.seq = 1;
  created.timeNs = nowNs();
  created.kind = RecordKind::Created;
  created.message = "journal created for " + describe(schema);
  insert->bind(1, std::string_view(created.message));
  insert->bind(2, created.timeNs);
  if (insert->step() != SQLITE_DONE) return db.lastError();
  if (auto e = db.exec("COMMIT")) return e;
  return std::nullopt;  // closing the connection checkpoints the WAL into the file
}

}  // namespace

std::optional<Error> createJournal(const std::filesystem::path& path, const Schema& schema) {
  // The watermark comes first and names the `created` record before the journal appears, so a
  // journal is never visible without it. One left by an earlier journal here keeps its history
  // from being silently restarted (a mark of seq 1 only is a creation that never finished).
  const auto markPath = Watermark::pathFor(path);
  auto mark = Watermark::open(markPath, true, true);
  if (!mark) return createError(path, mark.error().message);
  auto old = mark->read();
  if (!old) return createError(path, old.error().message);
  if (*old && (*old)->seq > 1)
    return Error{ErrorCode::Invalid, "journal " + path.string() + ": cannot create: the watermark " + markPath.string() +
                                         " records seq " + std::to_string((*old)->seq) +
                                         " of an earlier journal at this path (deleted or moved?): restore that journal, "
                                         "or remove the watermark to start a new history"};
  const std::string tmp = path.string() + ".creating." + std::to_string(::getpid());
  removeAside(tmp);  // a leftover of an earlier crashed creation by a process with our pid
  Record created;
  if (auto e = initialize(tmp, schema, created)) {
    removeAside(tmp);
    return createError(path, *e);
  }
  if (auto w = mark->write({created.seq, recordHash(created)}); !w) {
    removeAside(tmp);
    return createError(path, w.error().message);
  }
  if (!fsyncPath(tmp, O_RDONLY)) {
    const std::string why = std::strerror(errno);
    removeAside(tmp);
    return createError(path, "fsync: " + why);
  }
  // link() fails with EEXIST instead of replacing: a file that appeared meanwhile is never overwritten.
  const bool linked = ::link(tmp.c_str(), path.c_str()) == 0;
  const std::string why = linked ? "" : std::strerror(errno);
  removeAside(tmp);
  if (!linked) return createError(path, why);
  const auto dir = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  if (!fsyncPath(dir.string(), O_RDONLY | O_DIRECTORY)) return createError(path, "fsync of the directory failed");
  return std::nullopt;
}

std::optional<std::string> migrateSchema(const sql::Db& db, const std::map<std::string, StoredAttribute>& stored,
                                          const Schema& schema, const std::string& differences) {
  if (auto e = db.exec("BEGIN IMMEDIATE")) return e;
  if (!migrateRows(db, stored, schema, differences)) {
    std::string why = db.lastError();
    db.exec("ROLLBACK");
    return why;
  }
  return db.exec("COMMIT");
}

std::string schemaDifferences(const std::map<std::string, StoredAttribute>& stored, const Schema& schema) {
  std::string out;
  auto add = [&out](const std::string& s) { out += (out.empty() ? "" : "; ") + s; };
  for (const auto& a : schema.attributes()) {
    auto it = stored.find(a.name);
    if (it == stored.end()) {
      add("attribute '" + a.name + "' is not in the journal");
      continue;
    }
    const StoredAttribute& s = it->second;
    if (s.domain != joinDomain(a))
      add("attribute '" + a.name + "': domain {" + s.domain + "} in the journal, {" + joinDomain(a) + "} now");
    if (s.initial != a.domain[a.initial])
      add("attribute '" + a.name + "': initial value " + s.initial + " in the journal, " + a.domain[a.initial] +
          " now");
    if (s.reasonability != a.reasonability) add("attribute '" + a.name + "': reasonability flag differs");
  }
  for (const auto& [name, s] : stored) {
    auto found = schema.findAttribute(name);
    if (!found) add("attribute '" + name + "' is in the journal but not in the schema");
  }
  return out;
}

}  // namespace labseq::state
