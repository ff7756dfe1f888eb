#include <doctest/doctest.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <random>

#include "test/runtime/state/lab_schema.hpp"
#include "test/runtime/state/test_util.hpp"

using namespace labseq::state;
using labseq::Error;
using labseq::ErrorCode;
using testing::TempDir;
using testing::conds;

namespace {

// A journal with some history: unpark, pick (completed), then a failed hold.
void makeHistory(const std::filesystem::path& p, int samples = 0) {
  auto sm = StateMachine::create(p, testing::labSchema());
  REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  const Schema& s = sm->schema();
  REQUIRE(sm->complete(*sm->begin("UnparkCharger", "", conds(s, "holding=charger"), conds(s, "holding=false"))).ok());
  REQUIRE(sm->complete(*sm->begin("PickTubeStorage", "", conds(s, "holding=false, gripper=empty"), conds(s, "gripper=nunc"))).ok());
  auto hold = sm->begin("HoldTubeSampler", "", conds(s, "holding=false, gripper=nunc"), conds(s, "holding=sampler"));
  REQUIRE(sm->fail(*hold, "no contact").ok());
  for (int i = 0; i < samples; ++i)
    REQUIRE(sm->recordSample("barcode", "{\"n\": " + std::to_string(i) + ", \"pad\": \"" + std::string(200, 'x') + "\"}").ok());
}

// Opening must fail with `code`, name the file, contain `why`, and leave the bytes as they were.
void expectRefusedOpen(const std::filesystem::path& p, const Schema& schema, ErrorCode code, const std::string& why) {
  const std::string before = testing::readBytes(p);
  auto sm = StateMachine::open(p, schema);
  REQUIRE_FALSE(sm.ok());
  CHECK(sm.error().code == code);
  CHECK_MESSAGE(sm.error().message.find(p.string()) != std::string::npos, sm.error().message);
  CHECK_MESSAGE(sm.error().message.find(why) != std::string::npos, sm.error().message);
  CHECK(testing::readBytes(p) == before);
}

}  // namespace

TEST_CASE("reopen recovers the committed state, equal to an independent replay") {
  TempDir dir;
  const auto p = dir / "j.db";
  makeHistory(p);
  auto sm = StateMachine::open(p, testing::labSchema());
  REQUIRE(sm.ok());
  CHECK(sm->value(0) == kUnknown);  // holding: HoldTubeSampler failed
  CHECK(sm->value(1) == 1);         // gripper: nunc
  CHECK(sm->interruptedAtOpen().empty());
  const auto raw = testing::readRaw(p, testing::initialByName(sm->schema()));
  CHECK(raw.integrity == "ok");
  CHECK(raw.contiguous());
  CHECK(raw.oldValueMismatches == 0);
  CHECK(raw.replayed == testing::stateByName(*sm));
  CHECK(raw.snapshot == raw.replayed);
}

TEST_CASE("an invocation without an end is closed as interrupted and its CHANGES become unknown") {
  TempDir dir;
  const auto p = dir / "j.db";
  {
    auto sm = StateMachine::create(p, testing::labSchema());
    const Schema& s = sm->schema();
    REQUIRE(sm->begin("UnparkCharger", "", conds(s, "holding=charger"), conds(s, "holding=false, fridge=open")).ok());
  }  // destroyed mid-function, as if the process died
  auto sm = StateMachine::open(p, testing::labSchema());
  REQUIRE(sm.ok());
  REQUIRE(sm->interruptedAtOpen().size() == 1);
  CHECK(sm->interruptedAtOpen()[0].function == "UnparkCharger");
  CHECK(sm->value(0) == kUnknown);
  CHECK(sm->value(4) == kUnknown);
  CHECK(sm->value(1) == 0);
  HistoryFilter f;
  f.kind = RecordKind::End;
  const auto ends = sm->journal().history(f).value();
  REQUIRE(ends.size() == 1);
  CHECK(ends[0].outcome == Outcome::Interrupted);
  CHECK(ends[0].invocation == 2);
  auto refused = sm->check(conds(sm->schema(), "holding=false"));
  REQUIRE(refused);
  CHECK(refused->failures[0].current == kUnknown);
  sm = Error{ErrorCode::Invalid, "closed"};  // release the writer lock
  auto third = StateMachine::open(p, testing::labSchema());
  REQUIRE(third.ok());
  CHECK(third->interruptedAtOpen().empty());  // nothing left to close
}

TEST_CASE("a journal from a different attribute schema is refused and left untouched") {
  TempDir dir;
  const auto p = dir / "j.db";
  makeHistory(p);
  auto specs = testing::labSpecs();
  specs[1].domain.push_back("lid");
  specs.push_back({"door", {"shut", "ajar"}, "shut", false});
  expectRefusedOpen(p, Schema::create(specs).value(), ErrorCode::SchemaMismatch,
                      "attribute 'gripper': domain {empty,nunc,cedex} in the journal, {empty,nunc,cedex,lid} now; "
                      "attribute 'door' is not in the journal");
  auto fewer = testing::labSpecs();
  fewer.pop_back();
  expectRefusedOpen(p, Schema::create(fewer).value(), ErrorCode::SchemaMismatch,
                      "attribute 'fridge' is in the journal but not in the schema");
  CHECK(StateMachine::open(p, testing::labSchema()).ok());  // still a good journal
}

TEST_CASE("an explicit migration adds, drops and re-domains attributes in one journaled transaction") {
  TempDir dir;
  const auto p = dir / "j.db";
  makeHistory(p);  // gripper = nunc, holding = unknown
  auto specs = testing::labSpecs();
  specs[1].domain = {"empty", "cedex", "lid"};     // nunc (the current value) leaves the domain
  specs.push_back({"door", {"shut", "ajar"}, "ajar", false});
  specs.erase(specs.begin() + 4);                   // fridge removed
  const Schema next = Schema::create(specs).value();
  const Seq before = StateMachine::open(p, testing::labSchema())->journal().lastSeq();

  auto readOnly = Journal::open(p, next, Access::ReadOnly, SchemaChange::Migrate);
  REQUIRE_FALSE(readOnly.ok());
  CHECK(readOnly.error().code == ErrorCode::SchemaMismatch);

  auto sm = StateMachine::open(p, next, SchemaChange::Migrate);
  REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  CHECK(sm->journal().migrated().find("attribute 'fridge' is in the journal but not in the schema") != std::string::npos);
  CHECK(sm->value(next.findAttribute("door").value()) == 1);  // ajar: its initial value
  CHECK(sm->value(1) == kUnknown);                              // gripper was nunc
  CHECK(sm->value(0) == kUnknown);                              // holding untouched (was unknown)
  HistoryFilter f;
  f.fromNs = 0;
  const auto recs = sm->journal().history(f).value();
  const auto first = std::find_if(recs.begin(), recs.end(), [&](const Record& r) { return r.seq == before + 1; });
  REQUIRE(first != recs.end());
  CHECK(first->kind == RecordKind::Migrated);
  REQUIRE(recs.end() - first == 4);  // migrated + fridge removed + gripper unknown + door added
  CHECK(first[1].message == "schema migration: attribute removed");
  CHECK(first[1].oldValue == "closed");
  CHECK(first[2].attribute == "gripper");
  CHECK(first[3].newValue == "ajar");
  sm = Error{ErrorCode::Invalid, "closed"};

  auto again = StateMachine::open(p, next);  // the journal now has the new schema
  REQUIRE_MESSAGE(again.ok(), again.error().message);
  CHECK(again->journal().migrated().empty());
  const auto raw = testing::readRaw(p, testing::initialByName(testing::labSchema()));
  CHECK(raw.integrity == "ok");
  CHECK(raw.contiguous());
  again = Error{ErrorCode::Invalid, "closed"};
  CHECK(StateMachine::open(p, testing::labSchema()).error().code == ErrorCode::SchemaMismatch);
}

TEST_CASE("corrupt and foreign files are refused with the reason and never overwritten") {
  TempDir dir;
  const Schema schema = testing::labSchema();
  std::mt19937 rng(42);

  SUBCASE("random bytes") {
    std::string bytes(8192, '\0');
    for (char& c : bytes) c = static_cast<char>(rng());
    testing::writeBytes(dir / "r.db", bytes);
    expectRefusedOpen(dir / "r.db", schema, ErrorCode::Corrupt, "file is not a database");
  }
  SUBCASE("a text file") {
    testing::writeBytes(dir / "t.db", "barcode,position\nA17,3\n");
    expectRefusedOpen(dir / "t.db", schema, ErrorCode::Corrupt, "file is not a database");
  }
  SUBCASE("an empty file") {
    testing::writeBytes(dir / "e.db", "");
    expectRefusedOpen(dir / "e.db", schema, ErrorCode::Corrupt, "not a labseq journal");
  }
  SUBCASE("another application's SQLite database") {
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open((dir / "o.db").c_str(), &db) == SQLITE_OK);
    REQUIRE(sqlite3_exec(db, "CREATE TABLE t(x); INSERT INTO t VALUES(1);", nullptr, nullptr, nullptr) == SQLITE_OK);
    sqlite3_close(db);
    expectRefusedOpen(dir / "o.db", schema, ErrorCode::Corrupt, "not a labseq journal");
  }
  SUBCASE("a truncated journal") {
    const auto p = dir / "cut.db";
    makeHistory(p, 400);
    const std::string full = testing::readBytes(p);
    REQUIRE(full.size() > 16 * 4096);
    testing::writeBytes(p, full.substr(0, full.size() / 2));
    expectRefusedOpen(p, schema, ErrorCode::Corrupt, "");
  }
  SUBCASE("a journal with a damaged page") {
    const auto p = dir / "bad.db";
    makeHistory(p, 400);
    std::string bytes = testing::readBytes(p);
    for (std::size_t i = 4096 * 3; i < 4096 * 3 + 512; ++i) bytes[i] = static_cast<char>(rng());
    testing::writeBytes(p, bytes);
    expectRefusedOpen(p, schema, ErrorCode::Corrupt, "");
  }
  SUBCASE("a directory") {
    std::filesystem::create_directory(dir / "d.db");
    auto sm = StateMachine::open(dir / "d.db", schema);
    REQUIRE_FALSE(sm.ok());
    CHECK(sm.error().message == "journal " + (dir / "d.db").string() + ": is not a regular file");
  }
}

TEST_CASE("an unreadable journal is refused with the errno reason") {
  TempDir dir;
  const auto p = dir / "j.db";
  makeHistory(p);
  ::chmod(dir.path().c_str(), 0755);
  ::chmod(p.c_str(), 0);
  if (::geteuid() != 0) {
    auto sm = StateMachine::open(p, testing::labSchema());
    REQUIRE_FALSE(sm.ok());
    CHECK(sm.error().message == "journal " + p.string() + ": cannot open for reading and writing: Permission denied");
    return;
  }
  // root ignores file modes: drop to `nobody` in a child and report through the exit status.
  MESSAGE("running as root: the permission check runs in a child with uid/gid 65534");
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(3);
    auto sm = StateMachine::open(p, testing::labSchema());
    const bool ok = !sm.ok() && sm.error().code == ErrorCode::Io &&
                    sm.error().message == "journal " + p.string() + ": cannot open for reading and writing: Permission denied";
    ::_exit(ok ? 0 : 1);
  }
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  ::chmod(p.c_str(), 0644);
  CHECK(StateMachine::open(p, testing::labSchema()).ok());
}

TEST_CASE("a missing journal is refused, never recreated; create refuses an existing file") {
  TempDir dir;
  const auto p = dir / "j.db";
  auto missing = StateMachine::open(p, testing::labSchema());
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().code == ErrorCode::NotFound);
  CHECK(missing.error().message == "no journal at " + p.string() + ": create one with labseq state init");
  CHECK(Journal::open(p, testing::labSchema(), Access::ReadOnly).error().code == ErrorCode::NotFound);
  CHECK(std::filesystem::is_empty(dir.path()));  // nothing was created beside it either

  makeHistory(p);
  auto again = StateMachine::create(p, testing::labSchema());
  REQUIRE_FALSE(again.ok());
  CHECK(again.error().code == ErrorCode::Invalid);
  CHECK(again.error().message.find("already exists") != std::string::npos);
  CHECK(StateMachine::open(p, testing::labSchema())->value(1) == 1);  // the history is intact (gripper=nunc)

  std::filesystem::remove(p);  // deleted between runs: refused, not reborn in the initial state
  CHECK(StateMachine::open(p, testing::labSchema()).error().code == ErrorCode::NotFound);
}
