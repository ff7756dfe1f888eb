#include <doctest/doctest.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <random>

#include "lab_schema.hpp"
#include "test_util.hpp"

using namespace labseq::state;
using testing::TempDir;

namespace {

std::vector<Condition> conds(const Schema& s, const char* text) { return s.parse_conditions(text).value(); }

// A journal with some history: unpark, pick (completed), then a failed hold.
void make_history(const std::filesystem::path& p, int samples = 0) {
  auto sm = StateMachine::open(p, testing::lab_schema());
  REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  const Schema& s = sm->schema();
  REQUIRE(sm->complete(*sm->begin("UnparkCharger", "", conds(s, "holding=charger"), conds(s, "holding=false"))).ok());
  REQUIRE(sm->complete(*sm->begin("PickTubeStorage", "", conds(s, "holding=false, gripper=empty"), conds(s, "gripper=nunc"))).ok());
  auto hold = sm->begin("HoldTubeSampler", "", conds(s, "holding=false, gripper=nunc"), conds(s, "holding=sampler"));
  REQUIRE(sm->fail(*hold, "no contact").ok());
  for (int i = 0; i < samples; ++i)
    REQUIRE(sm->record_sample("barcode", "{\"n\": " + std::to_string(i) + ", \"pad\": \"" + std::string(200, 'x') + "\"}").ok());
}

// Opening must fail with `code`, name the file, contain `why`, and leave the bytes as they were.
void expect_refused_open(const std::filesystem::path& p, const Schema& schema, ErrorCode code, const std::string& why) {
  const std::string before = testing::read_bytes(p);
  auto sm = StateMachine::open(p, schema);
  REQUIRE_FALSE(sm.ok());
  CHECK(sm.error().code == code);
  CHECK_MESSAGE(sm.error().message.find(p.string()) != std::string::npos, sm.error().message);
  CHECK_MESSAGE(sm.error().message.find(why) != std::string::npos, sm.error().message);
  CHECK(testing::read_bytes(p) == before);
}

}  // namespace

TEST_CASE("reopen recovers the committed state, equal to an independent replay") {
  TempDir dir;
  const auto p = dir / "j.db";
  make_history(p);
  auto sm = StateMachine::open(p, testing::lab_schema());
  REQUIRE(sm.ok());
  CHECK(sm->value(0) == kUnknown);  // holding: HoldTubeSampler failed
  CHECK(sm->value(1) == 1);         // gripper: nunc
  CHECK(sm->interrupted_at_open().empty());
  const auto raw = testing::read_raw(p, testing::initial_by_name(sm->schema()));
  CHECK(raw.integrity == "ok");
  CHECK(raw.contiguous());
  CHECK(raw.old_value_mismatches == 0);
  CHECK(raw.replayed == testing::state_by_name(*sm));
  CHECK(raw.snapshot == raw.replayed);
}

TEST_CASE("an invocation without an end is closed as interrupted and its CHANGES become unknown") {
  TempDir dir;
  const auto p = dir / "j.db";
  {
    auto sm = StateMachine::open(p, testing::lab_schema());
    const Schema& s = sm->schema();
    REQUIRE(sm->begin("UnparkCharger", "", conds(s, "holding=charger"), conds(s, "holding=false, fridge=open")).ok());
  }  // destroyed mid-function, as if the process died
  auto sm = StateMachine::open(p, testing::lab_schema());
  REQUIRE(sm.ok());
  REQUIRE(sm->interrupted_at_open().size() == 1);
  CHECK(sm->interrupted_at_open()[0].function == "UnparkCharger");
  CHECK(sm->value(0) == kUnknown);
  CHECK(sm->value(4) == kUnknown);
  CHECK(sm->value(1) == 0);
  HistoryFilter f;
  f.kind = RecordKind::end;
  const auto ends = sm->journal().history(f).value();
  REQUIRE(ends.size() == 1);
  CHECK(ends[0].outcome == Outcome::interrupted);
  CHECK(ends[0].invocation == 2);
  auto refused = sm->check(conds(sm->schema(), "holding=false"));
  REQUIRE(refused);
  CHECK(refused->failures[0].current == kUnknown);
  sm = Error{ErrorCode::invalid, "closed"};  // release the writer lock
  auto third = StateMachine::open(p, testing::lab_schema());
  REQUIRE(third.ok());
  CHECK(third->interrupted_at_open().empty());  // nothing left to close
}

TEST_CASE("a journal from a different attribute schema is refused and left untouched") {
  TempDir dir;
  const auto p = dir / "j.db";
  make_history(p);
  auto specs = testing::lab_specs();
  specs[1].domain.push_back("lid");
  specs.push_back({"door", {"shut", "ajar"}, "shut", false});
  expect_refused_open(p, Schema::create(specs).value(), ErrorCode::schema_mismatch,
                      "attribute 'gripper': domain {empty,nunc,cedex} in the journal, {empty,nunc,cedex,lid} now; "
                      "attribute 'door' is not in the journal");
  auto fewer = testing::lab_specs();
  fewer.pop_back();
  expect_refused_open(p, Schema::create(fewer).value(), ErrorCode::schema_mismatch,
                      "attribute 'fridge' is in the journal but not in the schema");
  CHECK(StateMachine::open(p, testing::lab_schema()).ok());  // still a good journal
}

TEST_CASE("an explicit migration adds, drops and re-domains attributes in one journaled transaction") {
  TempDir dir;
  const auto p = dir / "j.db";
  make_history(p);  // gripper = nunc, holding = unknown
  auto specs = testing::lab_specs();
  specs[1].domain = {"empty", "cedex", "lid"};     // nunc (the current value) leaves the domain
  specs.push_back({"door", {"shut", "ajar"}, "ajar", false});
  specs.erase(specs.begin() + 4);                   // fridge removed
  const Schema next = Schema::create(specs).value();
  const Seq before = StateMachine::open(p, testing::lab_schema())->journal().last_seq();

  auto read_only = Journal::open(p, next, Access::read_only, SchemaChange::migrate);
  REQUIRE_FALSE(read_only.ok());
  CHECK(read_only.error().code == ErrorCode::schema_mismatch);

  auto sm = StateMachine::open(p, next, SchemaChange::migrate);
  REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  CHECK(sm->journal().migrated().find("attribute 'fridge' is in the journal but not in the schema") != std::string::npos);
  CHECK(sm->value(next.find_attribute("door").value()) == 1);  // ajar: its initial value
  CHECK(sm->value(1) == kUnknown);                              // gripper was nunc
  CHECK(sm->value(0) == kUnknown);                              // holding untouched (was unknown)
  HistoryFilter f;
  f.from_ns = 0;
  const auto recs = sm->journal().history(f).value();
  const auto first = std::find_if(recs.begin(), recs.end(), [&](const Record& r) { return r.seq == before + 1; });
  REQUIRE(first != recs.end());
  CHECK(first->kind == RecordKind::migrated);
  REQUIRE(recs.end() - first == 4);  // migrated + fridge removed + gripper unknown + door added
  CHECK(first[1].message == "schema migration: attribute removed");
  CHECK(first[1].old_value == "closed");
  CHECK(first[2].attribute == "gripper");
  CHECK(first[3].new_value == "ajar");
  sm = Error{ErrorCode::invalid, "closed"};

  auto again = StateMachine::open(p, next);  // the journal now has the new schema
  REQUIRE_MESSAGE(again.ok(), again.error().message);
  CHECK(again->journal().migrated().empty());
  const auto raw = testing::read_raw(p, testing::initial_by_name(testing::lab_schema()));
  CHECK(raw.integrity == "ok");
  CHECK(raw.contiguous());
  again = Error{ErrorCode::invalid, "closed"};
  CHECK(StateMachine::open(p, testing::lab_schema()).error().code == ErrorCode::schema_mismatch);
}

TEST_CASE("corrupt and foreign files are refused with the reason and never overwritten") {
  TempDir dir;
  const Schema schema = testing::lab_schema();
  std::mt19937 rng(42);

  SUBCASE("random bytes") {
    std::string bytes(8192, '\0');
    for (char& c : bytes) c = static_cast<char>(rng());
    testing::write_bytes(dir / "r.db", bytes);
    expect_refused_open(dir / "r.db", schema, ErrorCode::corrupt, "file is not a database");
  }
  SUBCASE("a text file") {
    testing::write_bytes(dir / "t.db", "barcode,position\nA17,3\n");
    expect_refused_open(dir / "t.db", schema, ErrorCode::corrupt, "file is not a database");
  }
  SUBCASE("an empty file") {
    testing::write_bytes(dir / "e.db", "");
    expect_refused_open(dir / "e.db", schema, ErrorCode::corrupt, "not a labseq journal");
  }
  SUBCASE("another application's SQLite database") {
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open((dir / "o.db").c_str(), &db) == SQLITE_OK);
    REQUIRE(sqlite3_exec(db, "CREATE TABLE t(x); INSERT INTO t VALUES(1);", nullptr, nullptr, nullptr) == SQLITE_OK);
    sqlite3_close(db);
    expect_refused_open(dir / "o.db", schema, ErrorCode::corrupt, "not a labseq journal");
  }
  SUBCASE("a truncated journal") {
    const auto p = dir / "cut.db";
    make_history(p, 400);
    const std::string full = testing::read_bytes(p);
    REQUIRE(full.size() > 16 * 4096);
    testing::write_bytes(p, full.substr(0, full.size() / 2));
    expect_refused_open(p, schema, ErrorCode::corrupt, "");
  }
  SUBCASE("a journal with a damaged page") {
    const auto p = dir / "bad.db";
    make_history(p, 400);
    std::string bytes = testing::read_bytes(p);
    for (std::size_t i = 4096 * 3; i < 4096 * 3 + 512; ++i) bytes[i] = static_cast<char>(rng());
    testing::write_bytes(p, bytes);
    expect_refused_open(p, schema, ErrorCode::corrupt, "");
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
  make_history(p);
  ::chmod(dir.path().c_str(), 0755);
  ::chmod(p.c_str(), 0);
  if (::geteuid() != 0) {
    auto sm = StateMachine::open(p, testing::lab_schema());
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
    auto sm = StateMachine::open(p, testing::lab_schema());
    const bool ok = !sm.ok() && sm.error().code == ErrorCode::io &&
                    sm.error().message == "journal " + p.string() + ": cannot open for reading and writing: Permission denied";
    ::_exit(ok ? 0 : 1);
  }
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  ::chmod(p.c_str(), 0644);
  CHECK(StateMachine::open(p, testing::lab_schema()).ok());
}
