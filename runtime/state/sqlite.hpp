// Minimal RAII over sqlite3: a connection and reusable prepared statements.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

struct sqlite3;
struct sqlite3_stmt;

namespace labseq::state::sql {

class Db {
 public:
  Db() = default;
  explicit Db(sqlite3* db) : db_(db) {}
  Db(Db&& o) noexcept : db_(std::exchange(o.db_, nullptr)) {}
  Db& operator=(Db&& o) noexcept;
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  ~Db();

  sqlite3* get() const { return db_; }
  std::string lastError() const;
  // Runs SQL without results; on failure returns sqlite's message.
  std::optional<std::string> exec(const char* sql) const;

 private:
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  Statement() = default;
  Statement(Statement&& o) noexcept : s_(std::exchange(o.s_, nullptr)) {}
  Statement& operator=(Statement&& o) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // Returns std::nullopt and leaves the statement empty on failure (read db.lastError()).
  static std::optional<Statement> prepare(const Db& db, const char* sql);

  void bind(int i, std::int64_t v);
  void bind(int i, std::string_view v);     // an empty view binds NULL
  void bindOptional(int i, const std::optional<std::string>& v);  // nullopt binds NULL
  int step();                               // SQLITE_ROW, SQLITE_DONE or an error code
  void reset();                             // reset + clear bindings, ready for reuse
  std::int64_t columnInt(int i) const;
  std::optional<std::string> columnText(int i) const;  // NULL -> nullopt
  std::string columnString(int i) const;                // NULL -> ""

 private:
  sqlite3_stmt* s_ = nullptr;
};

}  // namespace labseq::state::sql
