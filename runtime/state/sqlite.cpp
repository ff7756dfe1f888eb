#include "runtime/state/sqlite.hpp"

#include <sqlite3.h>

#include <utility>

namespace labseq::state::sql {

Db& Db::operator=(Db&& o) noexcept {
  if (this != &o) {
    sqlite3_close(db_);
    db_ = std::exchange(o.db_, nullptr);
  }
  return *this;
}

Db::~Db() { sqlite3_close(db_); }

std::string Db::lastError() const { return db_ ? sqlite3_errmsg(db_) : "out of memory"; }

std::optional<std::string> Db::exec(const char* sql) const {
  char* msg = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &msg) == SQLITE_OK) return std::nullopt;
  std::string out = msg ? msg : lastError();
  sqlite3_free(msg);
  return out;
}

Statement& Statement::operator=(Statement&& o) noexcept {
  if (this != &o) {
    sqlite3_finalize(s_);
    s_ = std::exchange(o.s_, nullptr);
  }
  return *this;
}

Statement::~Statement() { sqlite3_finalize(s_); }

std::optional<Statement> Statement::prepare(const Db& db, const char* sql) {
  Statement st;
  if (sqlite3_prepare_v3(db.get(), sql, -1, SQLITE_PREPARE_PERSISTENT, &st.s_, nullptr) != SQLITE_OK)
    return std::nullopt;
  return st;
}

void Statement::bind(int i, std::int64_t v) { sqlite3_bind_int64(s_, i, v); }

void Statement::bind(int i, std::string_view v) {
  if (v.empty())
    sqlite3_bind_null(s_, i);
  else
    sqlite3_bind_text(s_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
}

void Statement::bindOptional(int i, const std::optional<std::string>& v) {
  if (v)
    sqlite3_bind_text(s_, i, v->data(), static_cast<int>(v->size()), SQLITE_TRANSIENT);
  else
    sqlite3_bind_null(s_, i);
}

int Statement::step() { return sqlite3_step(s_); }

void Statement::reset() {
  sqlite3_reset(s_);
  sqlite3_clear_bindings(s_);
}

std::int64_t Statement::columnInt(int i) const { return sqlite3_column_int64(s_, i); }

std::optional<std::string> Statement::columnText(int i) const {
  const auto* p = sqlite3_column_text(s_, i);
  if (!p) return std::nullopt;
  return std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(s_, i)));
}

std::string Statement::columnString(int i) const { return columnText(i).value_or(std::string()); }

}  // namespace labseq::state::sql
