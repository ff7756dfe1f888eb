#include "state/journal_format.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "state/journal.hpp"
#include "state/sqlite.hpp"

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

std::string join_domain(const Attribute& a) {
  std::string out;
  for (std::size_t i = 0; i < a.domain.size(); ++i) out += (i ? "," : "") + a.domain[i];
  return out;
}

std::string describe(const Schema& schema) {
  std::string out;
  for (const auto& a : schema.attributes())
    out += (out.empty() ? "" : " ") + a.name + "{" + join_domain(a) + "}=" + a.domain[a.initial] +
           (a.reasonability ? "(reasonability)" : "");
  return out;
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Error create_error(const std::filesystem::path& path, const std::string& why) {
  return Error{ErrorCode::io, "journal " + path.string() + ": cannot create: " + why};
}

void remove_aside(const std::string& tmp) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) ::unlink((tmp + suffix).c_str());
}

bool fsync_path(const std::string& p, int flags) {
  const int fd = ::open(p.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

// (Re)writes the `attributes` table from `schema`.
bool write_attributes(const sql::Db& db, const Schema& schema) {
  auto attr = sql::Statement::prepare(
      db, "INSERT INTO attributes(position, name, domain, initial, reasonability) VALUES(?1,?2,?3,?4,?5)");
  if (!attr || db.exec("DELETE FROM attributes")) return false;
  for (std::size_t i = 0; i < schema.size(); ++i) {
    const Attribute& a = schema.attribute(static_cast<AttrIndex>(i));
    attr->bind(1, static_cast<std::int64_t>(i));
    attr->bind(2, std::string_view(a.name));
    attr->bind(3, std::string_view(join_domain(a)));
    attr->bind(4, std::string_view(a.domain[a.initial]));
    attr->bind(5, std::int64_t{a.reasonability ? 1 : 0});
    if (attr->step() != SQLITE_DONE) return false;
    attr->reset();
  }
  return true;
}

// The body of migrate_schema, inside its transaction.
bool migrate_rows(const sql::Db& db, const std::map<std::string, StoredAttribute>& stored, const Schema& schema,
                  const std::string& differences) {
  auto max_seq = sql::Statement::prepare(db, "SELECT coalesce(max(seq), 0) FROM events");
  auto read_snap = sql::Statement::prepare(db, "SELECT attribute, value FROM snapshot");
  auto set_snap = sql::Statement::prepare(db, "INSERT OR REPLACE INTO snapshot(attribute, value) VALUES(?1,?2)");
  auto drop_snap = sql::Statement::prepare(db, "DELETE FROM snapshot WHERE attribute=?1");
  auto event = sql::Statement::prepare(
      db, "INSERT INTO events(seq, time_ns, kind, attribute, old_value, new_value, message) VALUES(?1,?2,?3,?4,?5,?6,?7)");
  if (!max_seq || !read_snap || !set_snap || !drop_snap || !event || max_seq->step() != SQLITE_ROW) return false;
  Seq seq = max_seq->column_int(0);
  std::map<std::string, std::optional<std::string>> snapshot;
  while (read_snap->step() == SQLITE_ROW) snapshot[read_snap->column_string(0)] = read_snap->column_text(1);
  const std::int64_t t = now_ns();
  auto record = [&](std::string_view kind, std::string_view attr, const std::optional<std::string>& from,
                    const std::optional<std::string>& to, const std::string& why) {
    event->bind(1, ++seq);
    event->bind(2, t);
    event->bind(3, kind);
    event->bind(4, attr);
    event->bind_optional(5, from);
    event->bind_optional(6, to);
    event->bind(7, std::string_view(why));
    const bool ok = event->step() == SQLITE_DONE;
    event->reset();
    return ok;
  };
  auto set = [&](const std::string& attr, const std::optional<std::string>& v) {
    set_snap->bind(1, std::string_view(attr));
    set_snap->bind_optional(2, v);
    const bool ok = set_snap->step() == SQLITE_DONE;
    set_snap->reset();
    return ok;
  };
  if (!record("migrated", "", std::nullopt, std::nullopt, "schema migrated: " + differences)) return false;
  for (const auto& [name, old] : stored) {
    if (schema.find_attribute(name).ok()) continue;
    const auto last = snapshot[name];
    drop_snap->bind(1, std::string_view(name));
    const bool dropped = drop_snap->step() == SQLITE_DONE;
    drop_snap->reset();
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
  return write_attributes(db, schema);
}

// Writes format, tables, attributes, initial snapshot and the `created` record into a fresh file.
std::optional<std::string> initialize(const std::string& file, const Schema& schema) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(file.c_str(), &raw, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  sql::Db db(raw);
  if (rc != SQLITE_OK) return db.last_error();
  // synchronous=OFF is safe here: the file is invisible until create_journal fsyncs and links it.
  const std::string pragmas = "PRAGMA journal_mode=WAL; PRAGMA synchronous=OFF; BEGIN; PRAGMA application_id=" +
                              std::to_string(kJournalAppId) + "; PRAGMA user_version=" +
                              std::to_string(kJournalFormat) + ";";
  if (auto e = db.exec(pragmas.c_str())) return e;
  if (auto e = db.exec(kTables)) return e;
  auto snap = sql::Statement::prepare(db, "INSERT INTO snapshot(attribute, value) VALUES(?1,?2)");
  auto created = sql::Statement::prepare(
      db, "INSERT INTO events(seq, time_ns, kind, message) VALUES(1, ?2, 'created', ?1)");
  if (!snap || !created) return db.last_error();
  if (!write_attributes(db, schema)) return db.last_error();
  for (const auto& a : schema.attributes()) {
    snap->bind(1, std::string_view(a.name));
    snap->bind(2, std::string_view(a.domain[a.initial]));
    if (snap->step() != SQLITE_DONE) return db.last_error();
    snap->reset();
  }
  created->bind(1, std::string_view("journal created for " + describe(schema)));
  created->bind(2, now_ns());
  if (created->step() != SQLITE_DONE) return db.last_error();
  if (auto e = db.exec("COMMIT")) return e;
  return std::nullopt;  // closing the connection checkpoints the WAL into the file
}

}  // namespace

std::optional<Error> create_journal(const std::filesystem::path& path, const Schema& schema) {
  const std::string tmp = path.string() + ".creating." + std::to_string(::getpid());
  remove_aside(tmp);  // a leftover of an earlier crashed creation by a process with our pid
  if (auto e = initialize(tmp, schema)) {
    remove_aside(tmp);
    return create_error(path, *e);
  }
  if (!fsync_path(tmp, O_RDONLY)) {
    const std::string why = std::strerror(errno);
    remove_aside(tmp);
    return create_error(path, "fsync: " + why);
  }
  // link() fails with EEXIST instead of replacing: a file that appeared meanwhile is never overwritten.
  const bool linked = ::link(tmp.c_str(), path.c_str()) == 0;
  const std::string why = linked ? "" : std::strerror(errno);
  remove_aside(tmp);
  if (!linked) return create_error(path, why);
  const auto dir = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  if (!fsync_path(dir.string(), O_RDONLY | O_DIRECTORY)) return create_error(path, "fsync of the directory failed");
  return std::nullopt;
}

std::optional<std::string> migrate_schema(const sql::Db& db, const std::map<std::string, StoredAttribute>& stored,
                                          const Schema& schema, const std::string& differences) {
  if (auto e = db.exec("BEGIN IMMEDIATE")) return e;
  if (!migrate_rows(db, stored, schema, differences)) {
    std::string why = db.last_error();
    db.exec("ROLLBACK");
    return why;
  }
  return db.exec("COMMIT");
}

std::string schema_differences(const std::map<std::string, StoredAttribute>& stored, const Schema& schema) {
  std::string out;
  auto add = [&out](const std::string& s) { out += (out.empty() ? "" : "; ") + s; };
  for (const auto& a : schema.attributes()) {
    auto it = stored.find(a.name);
    if (it == stored.end()) {
      add("attribute '" + a.name + "' is not in the journal");
      continue;
    }
    const StoredAttribute& s = it->second;
    if (s.domain != join_domain(a))
      add("attribute '" + a.name + "': domain {" + s.domain + "} in the journal, {" + join_domain(a) + "} now");
    if (s.initial != a.domain[a.initial])
      add("attribute '" + a.name + "': initial value " + s.initial + " in the journal, " + a.domain[a.initial] +
          " now");
    if (s.reasonability != a.reasonability) add("attribute '" + a.name + "': reasonability flag differs");
  }
  for (const auto& [name, s] : stored) {
    auto found = schema.find_attribute(name);
    if (!found) add("attribute '" + name + "' is in the journal but not in the schema");
  }
  return out;
}

}  // namespace labseq::state
