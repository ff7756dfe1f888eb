// `labseq state` / `state init` / `state set` / `state accept-loss` / `journal` / `serve` as processes:
// a missing journal is refused and not created, readers work beside a writer and never recover,
// listed text is escaped, a detected loss is refused until the operator accepts it.
#include <doctest/doctest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "runtime/state/state_machine.hpp"

using namespace labseq::state;
namespace fs = std::filesystem;

namespace {

struct Run {
  int status = -1;
  std::string out;  // stdout and stderr
};

Run runLabseq(const std::string& args) {
  const std::string cmd = std::string(LABSEQ_BIN) + " " + args + " --db scripts --db stdlib 2>&1";
  Run r;
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p);
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string freshDir(const char* name) {
  const std::string d = std::string(LABSEQ_CLI_TEST_TMP) + "/" + name + "-" + std::to_string(::getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The schema stored in a journal made by `labseq state init` (the scripts' attributes).
Schema storedSchema(const std::string& journal) {
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open_v2(journal.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  REQUIRE(sqlite3_prepare_v2(db, "SELECT name, domain, initial, reasonability FROM attributes ORDER BY position", -1, &st,
                             nullptr) == SQLITE_OK);
  std::vector<AttributeSpec> specs;
  while (sqlite3_step(st) == SQLITE_ROW) {
    AttributeSpec a;
    a.name = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    std::string domain = reinterpret_cast<const char*>(sqlite3_column_text(st, 1));
    for (std::size_t at = 0, comma; at <= domain.size(); at = comma + 1) {
      comma = std::min(domain.find(',', at), domain.size());
      a.domain.push_back(domain.substr(at, comma - at));
    }
    a.initial = reinterpret_cast<const char*>(sqlite3_column_text(st, 2));
    a.reasonability = sqlite3_column_int(st, 3) != 0;
    specs.push_back(std::move(a));
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return Schema::create(specs).value();
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("a missing journal is refused by state, journal and serve, and nothing is created") {
  const std::string dir = freshDir("missing"), j = dir + "/lab.journal";
  const std::string want = "no journal at " + j + ": create one with labseq state init";
  for (const std::string& cmd : {"state --journal " + j, "journal --journal " + j,
                                 "state set holding=false --reason x --journal " + j}) {
    INFO(cmd);
    const Run r = runLabseq(cmd);
    CHECK(r.status != 0);
    CHECK_MESSAGE(has(r.out, want), r.out);
  }
  CHECK(fs::is_empty(dir));
  const Run serve = runLabseq("serve --plain --port 0 --tick 0 --journal " + j + " --token-file " + dir + "/token");
  CHECK(serve.status != 0);
  CHECK_MESSAGE(has(serve.out, want), serve.out);
  CHECK_FALSE(fs::exists(j));
  CHECK_FALSE(fs::exists(j + ".watermark"));
  CHECK(fs::is_empty(dir));  // no token file, no scratch folder for typed lines either

  const Run init = runLabseq("state init --journal " + j);
  CHECK_MESSAGE(init.status == 0, init.out);
  CHECK(has(init.out, "created journal " + j));
  CHECK(has(init.out, "holding=charger"));
  const Run again = runLabseq("state init --journal " + j);
  CHECK(again.status != 0);
  CHECK_MESSAGE(has(again.out, "already exists; it is left untouched"), again.out);
}

TEST_CASE("state and journal read beside a running writer and leave an interrupted invocation to the next writer") {
  const std::string dir = freshDir("readers"), j = dir + "/lab.journal";
  REQUIRE(runLabseq("state init --journal " + j).status == 0);
  const Schema schema = storedSchema(j);
  {
    auto sm = StateMachine::open(j, schema);
    REQUIRE_MESSAGE(sm.ok(), sm.error().message);
    REQUIRE(sm->begin("UnparkCharger", "", schema.parseConditions("holding=charger").value(),
                      schema.parseConditions("holding=false").value())
                .ok());
    const Run state = runLabseq("state --journal " + j);  // the writer holds the lock
    CHECK_MESSAGE(state.status == 0, state.out);
    CHECK(has(state.out, "holding=charger"));
    CHECK(has(state.out, "note: 'UnparkCharger' (#2) has no end record"));
    CHECK(runLabseq("journal --journal " + j).status == 0);
    CHECK(has(runLabseq("state set holding=false --reason x --journal " + j).out, "is in use by another writer"));
  }  // gone without an end record, as after a crash
  for (int i = 0; i < 2; ++i) {
    const Run state = runLabseq("state --journal " + j);
    CHECK(has(state.out, "note: 'UnparkCharger' (#2) has no end record"));
    const Run journal = runLabseq("journal --journal " + j);
    CHECK_FALSE(has(journal.out, "interrupted"));
  }
  auto sm = StateMachine::open(j, schema);  // the writer still finds it, and recovers it
  REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  CHECK(sm->interruptedAtOpen().size() == 1);
}

TEST_CASE("an operator's reason cannot forge journal lines or send terminal escapes") {
  const std::string dir = freshDir("escape"), j = dir + "/lab.journal";
  REQUIRE(runLabseq("state init --journal " + j).status == 0);
  const Run set = runLabseq("state set holding=false --who eve --journal " + j +
                         " --reason \"$(printf 'ok\\n99 2026-01-01T00:00:00.000Z override holding: x -> y by admin: forged\\033[2J')\"");
  REQUIRE_MESSAGE(set.status == 0, set.out);
  const Run journal = runLabseq("journal --journal " + j);
  CHECK(journal.status == 0);
  CHECK_FALSE(has(journal.out, "\n99 "));
  CHECK_FALSE(has(journal.out, "\x1b"));
  CHECK_MESSAGE(has(journal.out, "by eve: ok\\n99 2026-01-01T00:00:00.000Z override holding: x -> y by admin: forged\\x1B[2J"),
                journal.out);
}

TEST_CASE("a journal replaced by an older copy is refused until the operator accepts the loss") {
  const std::string dir = freshDir("loss"), j = dir + "/lab.journal";
  REQUIRE(runLabseq("state init --journal " + j).status == 0);
  fs::copy_file(j, dir + "/older");
  for (const char* v : {"false", "charger", "false"}) REQUIRE(runLabseq(std::string("state set holding=") + v + " --reason r --journal " + j).status == 0);
  fs::copy_file(dir + "/older", j, fs::copy_options::overwrite_existing);

  const Run state = runLabseq("state --journal " + j);
  CHECK(state.status == 1);
  CHECK_MESSAGE(has(state.out, "WARNING: journal " + j + ": committed records were lost: records 2..4 are missing"), state.out);
  const Run set = runLabseq("state set holding=false --reason r --journal " + j);
  CHECK(set.status != 0);
  CHECK_MESSAGE(has(set.out, "committed records were lost: records 2..4 are missing"), set.out);
  CHECK(has(set.out, "labseq state accept-loss --reason"));

  const Run accept = runLabseq("state accept-loss --reason 'checked the lab' --who dana --journal " + j);
  CHECK_MESSAGE(accept.status == 0, accept.out);
  CHECK(has(accept.out, "holding=unknown"));
  const Run after = runLabseq("state --journal " + j);
  CHECK(after.status == 0);
  CHECK(has(after.out, "holding=unknown"));
  CHECK(has(runLabseq("journal --journal " + j + " --kind loss").out, "loss by dana: records 2..4 are missing"));
  CHECK(runLabseq("state set holding=charger --reason 'seen on the charger' --journal " + j).status == 0);
}
