#include "test/runtime/state/raw_journal.hpp"

#include <sqlite3.h>

#include <set>
#include <sstream>

namespace labseq::state::testing {
namespace {

std::optional<std::string> text(sqlite3_stmt* st, int i) {
  const auto* p = sqlite3_column_text(st, i);
  if (!p) return std::nullopt;
  return std::string(reinterpret_cast<const char*>(p));
}

}  // namespace

bool RawJournal::contiguous() const {
  for (std::size_t i = 0; i < seqs.size(); ++i)
    if (seqs[i] != static_cast<long long>(i) + 1) return false;
  return true;
}

RawJournal readRaw(const std::filesystem::path& path, const RawState& initial) {
  RawJournal raw;
  raw.replayed = initial;
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    raw.error = sqlite3_errmsg(db);
    sqlite3_close(db);
    return raw;
  }
  auto query = [&](const char* sql, auto&& row) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql, -1, &st, nullptr) != SQLITE_OK) {
      raw.error = sqlite3_errmsg(db);
      return;
    }
    int rc = 0;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) row(st);
    if (rc != SQLITE_DONE) raw.error = sqlite3_errmsg(db);
    sqlite3_finalize(st);
  };
  query("PRAGMA integrity_check", [&](sqlite3_stmt* st) { raw.integrity += text(st, 0).value_or("?"); });
  query("SELECT attribute, value FROM snapshot", [&](sqlite3_stmt* st) { raw.snapshot[*text(st, 0)] = text(st, 1); });
  std::map<long long, std::string> open;
  query("SELECT seq, kind, invocation, changes, attribute, old_value, new_value FROM events ORDER BY seq",
        [&](sqlite3_stmt* st) {
          const long long seq = sqlite3_column_int64(st, 0);
          const std::string kind = text(st, 1).value_or("");
          raw.seqs.push_back(seq);
          ++raw.kinds[kind];
          if (kind == "start") open[seq] = text(st, 3).value_or("");
          if (kind == "end") open.erase(sqlite3_column_int64(st, 2));
          if (kind == "change" || kind == "override") {
            const std::string attr = text(st, 4).value_or("");
            if (raw.replayed[attr] != text(st, 5)) ++raw.oldValueMismatches;
            raw.replayed[attr] = text(st, 6);
          }
        });
  for (const auto& [seq, changes] : open) raw.openChanges.push_back(changes);
  sqlite3_close(db);
  return raw;
}

RawState expectedAfterRecovery(const RawJournal& raw) {
  RawState state = raw.replayed;
  for (const std::string& changes : raw.openChanges) {
    std::istringstream in(changes);
    std::string term;
    while (in >> term) {
      if (!term.empty() && term.back() == ',') term.pop_back();
      state[term.substr(0, term.find('='))] = std::nullopt;
    }
  }
  return state;
}

}  // namespace labseq::state::testing
