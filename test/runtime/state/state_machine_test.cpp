#include <doctest/doctest.h>
#include <sqlite3.h>

#include "test/runtime/state/lab_schema.hpp"
#include "test/runtime/state/test_util.hpp"

using namespace labseq::state;
using labseq::ErrorCode;
using testing::TempDir;
using testing::conds;

namespace {

// A new journal at `p` (every caller passes a fresh directory).
StateMachine openLab(const std::filesystem::path& p) {
  auto sm = StateMachine::create(p, testing::labSchema());
  REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  return std::move(*sm);
}

std::vector<Record> allRecords(const StateMachine& sm) {
  HistoryFilter f;
  f.limit = 1'000'000;
  return sm.journal().history(f).value();
}

}  // namespace

TEST_CASE("check passes or names attribute, live value and requirement") {
  TempDir dir;
  StateMachine sm = openLab(dir / "j.db");
  const Schema& s = sm.schema();
  CHECK_FALSE(sm.check(conds(s, "holding=charger, gripper=empty")));
  auto refusal = sm.check(conds(s, "holding=false, gripper=empty, fridge=open"));
  REQUIRE(refusal);
  CHECK(refusal->failures.size() == 2);
  CHECK(refusal->message(s) == "requires holding=false, but holding is charger; requires fridge=open, but fridge is closed");
}

TEST_CASE("a refused begin is journaled as start + refused end and changes nothing") {
  TempDir dir;
  StateMachine sm = openLab(dir / "j.db");
  const Schema& s = sm.schema();
  const auto before = testing::stateByName(sm);
  auto id = sm.begin("HoldTubeSampler", "", conds(s, "holding=false, gripper=nunc"), conds(s, "holding=sampler"));
  REQUIRE_FALSE(id.ok());
  CHECK(id.error().code == ErrorCode::Refused);
  CHECK(id.error().message ==
        "HoldTubeSampler refused: requires holding=false, but holding is charger; requires gripper=nunc, but gripper is empty");
  CHECK(testing::stateByName(sm) == before);
  const auto recs = allRecords(sm);
  REQUIRE(recs.size() == 3);  // created, start, end
  CHECK(recs[1].kind == RecordKind::Start);
  CHECK(recs[1].function == "HoldTubeSampler");
  CHECK(recs[2].kind == RecordKind::End);
  CHECK(recs[2].outcome == Outcome::Refused);
  CHECK(recs[2].invocation == recs[1].seq);
  CHECK(recs[2].message == "requires holding=false, but holding is charger; requires gripper=nunc, but gripper is empty");
}

TEST_CASE("complete applies CHANGES with journaled old/new values") {
  TempDir dir;
  StateMachine sm = openLab(dir / "j.db");
  const Schema& s = sm.schema();
  auto id = sm.begin("UnparkCharger", "speed=0.5", conds(s, "holding=charger"), conds(s, "holding=false, gripper=empty"));
  REQUIRE(id.ok());
  CHECK(sm.value(0) == 1);  // unchanged until complete
  REQUIRE(sm.complete(*id).ok());
  CHECK(sm.value(0) == 0);
  const auto recs = allRecords(sm);
  REQUIRE(recs.size() == 4);  // created, start, end, one change (gripper was already empty)
  CHECK(recs[1].arguments == "speed=0.5");
  CHECK(recs[1].changes == "holding=false, gripper=empty");
  CHECK(recs[2].outcome == Outcome::Success);
  CHECK(recs[3].kind == RecordKind::Change);
  CHECK(recs[3].attribute == "holding");
  CHECK(recs[3].oldValue == "charger");
  CHECK(recs[3].newValue == "false");
  CHECK(recs[3].message == "UnparkCharger completed");
  auto again = sm.complete(*id);
  REQUIRE_FALSE(again.ok());
  CHECK(again.error().code == ErrorCode::NotActive);
}

TEST_CASE("fail and abort mark CHANGES unknown; REQUIRES on unknown is refused until an override") {
  TempDir dir;
  StateMachine sm = openLab(dir / "j.db");
  const Schema& s = sm.schema();
  auto unpark = sm.begin("UnparkCharger", "", conds(s, "holding=charger"), conds(s, "holding=false"));
  REQUIRE(sm.complete(*unpark).ok());
  auto pick = sm.begin("PickTubeStorage", "", conds(s, "holding=false, gripper=empty"), conds(s, "gripper=nunc"));
  REQUIRE(pick.ok());
  REQUIRE(sm.fail(*pick, "tube not found").ok());
  CHECK(sm.value(1) == kUnknown);
  CHECK(sm.value(0) == 0);  // not in CHANGES: untouched

  auto refused = sm.begin("PickTubeStorage", "", conds(s, "holding=false, gripper=empty"), conds(s, "gripper=nunc"));
  REQUIRE_FALSE(refused.ok());
  CHECK(refused.error().message.find("requires gripper=empty, but gripper is unknown") != std::string::npos);

  auto noReason = sm.overrideValue(1, 0, "", "alice");
  REQUIRE_FALSE(noReason.ok());
  CHECK(noReason.error().message == "override of 'gripper' needs a reason");
  REQUIRE(sm.overrideValue(1, 0, "gripper inspected, empty", "alice").ok());
  CHECK(sm.value(1) == 0);
  const auto last = allRecords(sm).back();
  CHECK(last.kind == RecordKind::Override);
  CHECK(last.attribute == "gripper");
  CHECK(last.oldValue == std::nullopt);
  CHECK(last.newValue == "empty");
  CHECK(last.who == "alice");
  CHECK(last.message == "gripper inspected, empty");

  auto retry = sm.begin("PickTubeStorage", "", conds(s, "holding=false, gripper=empty"), conds(s, "gripper=nunc, fridge=open"));
  REQUIRE(retry.ok());
  REQUIRE(sm.abort(*retry, "operator pressed stop").ok());
  CHECK(sm.value(1) == kUnknown);
  CHECK(sm.value(4) == kUnknown);
  const auto recs = allRecords(sm);
  CHECK(recs[recs.size() - 3].outcome == Outcome::Aborted);
  CHECK(recs[recs.size() - 3].message == "operator pressed stop");
  CHECK(recs.back().newValue == std::nullopt);
}

TEST_CASE("the in-memory state is only updated after the commit returned") {
  TempDir dir;
  StateMachine a = openLab(dir / "j.db");
  auto id = a.begin("UnparkCharger", "", conds(a.schema(), "holding=charger"), conds(a.schema(), "holding=false"));
  REQUIRE(id.ok());
  sqlite3* db = nullptr;  // a foreign writer appends behind a's back
  REQUIRE(sqlite3_open((dir / "j.db").c_str(), &db) == SQLITE_OK);
  REQUIRE(sqlite3_exec(db, "INSERT INTO events(seq, time_ns, kind) VALUES(3, 0, 'sample')", nullptr, nullptr, nullptr) ==
          SQLITE_OK);
  sqlite3_close(db);
  auto r = a.complete(*id);  // its commit is refused
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == ErrorCode::InUse);
  CHECK(r.error().message.find("was written by another process (last seq 3, expected 2)") != std::string::npos);
  CHECK(a.value(0) == 1);  // still charger: nothing was committed
}

TEST_CASE("a second writer is refused while the first holds the journal") {
  TempDir dir;
  StateMachine a = openLab(dir / "j.db");
  auto id = a.begin("UnparkCharger", "", conds(a.schema(), "holding=charger"), conds(a.schema(), "holding=false"));
  REQUIRE(id.ok());
  auto b = StateMachine::open(dir / "j.db", testing::labSchema());
  REQUIRE_FALSE(b.ok());
  CHECK(b.error().code == ErrorCode::InUse);
  CHECK(b.error().message == "journal " + (dir / "j.db").string() + ": is in use by another writer (the file " +
                                 (dir / "j.db").string() + " is locked, under this or another name)");
  auto reader = Journal::open(dir / "j.db", testing::labSchema(), Access::ReadOnly);
  REQUIRE_MESSAGE(reader.ok(), reader.error().message);
  CHECK(reader->history({}).value().size() == 2);
  Record r;
  CHECK(reader->commit(std::span(&r, 1), {}).error().code == ErrorCode::Invalid);
  REQUIRE(a.complete(*id).ok());  // a was not disturbed
  CHECK(a.value(0) == 0);
}

TEST_CASE("bad arguments to begin and override") {
  TempDir dir;
  StateMachine sm = openLab(dir / "j.db");
  const std::vector<Condition> bad{{0, 9}};
  auto r = sm.begin("F", "", bad, {});
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message == "F REQUIRES: value index 9 out of range for 'holding'");
  CHECK(sm.overrideValue(7, 0, "x", "y").error().message == "override: attribute index 7 out of range");
  CHECK(sm.overrideValue(0, 0, "x", "").error().message == "override of 'holding' needs the operator's name");
  CHECK(sm.journal().lastSeq() == 1);  // nothing journaled
}

TEST_CASE("sample records and history filters") {
  TempDir dir;
  StateMachine sm = openLab(dir / "j.db");
  REQUIRE(sm.recordSample("barcode", R"({"tube": "A17", "code": "4006381333931"})").ok());
  auto bad = sm.recordSample("cellcount", "{not json");
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().message == "sample record 'cellcount': value is not valid JSON");
  REQUIRE(sm.overrideValue(4, 1, "opened by hand", "carol").ok());
  REQUIRE(sm.recordSample("fridge", R"({"slot": 3})").ok());

  HistoryFilter samples;
  samples.kind = RecordKind::Sample;
  auto s = sm.journal().history(samples).value();
  REQUIRE(s.size() == 2);
  CHECK(s[0].key == "barcode");
  CHECK(s[1].value == R"({"slot": 3})");

  HistoryFilter latest;
  latest.limit = 2;
  auto l = sm.journal().history(latest).value();
  REQUIRE(l.size() == 2);
  CHECK(l[0].kind == RecordKind::Override);  // oldest first among the latest two
  CHECK(l[1].seq == sm.journal().lastSeq());

  HistoryFilter future;
  future.fromNs = l[1].timeNs + 1;
  CHECK(sm.journal().history(future).value().empty());
  HistoryFilter past;
  past.toNs = l[0].timeNs - 1;
  for (const Record& r : sm.journal().history(past).value()) CHECK(r.timeNs < l[0].timeNs);
  CHECK(formatRecord(l[0]).find("override fridge: closed -> open by carol: opened by hand") != std::string::npos);
}

TEST_CASE("format_record gives one readable line per kind for `labseq journal`") {
  TempDir dir;
  StateMachine sm = openLab(dir / "j.db");
  const Schema& s = sm.schema();
  auto id = sm.begin("UnparkCharger", "speed=0.5", conds(s, "holding=charger"), conds(s, "holding=false"));
  REQUIRE(sm.fail(*id, "bumper hit").ok());
  REQUIRE(sm.overrideValue(0, 0, "checked by hand", "dana").ok());
  REQUIRE(sm.recordSample("barcode", R"({"code": "A17"})").ok());
  HistoryFilter all;
  all.limit = -1;
  std::vector<std::string> lines;
  for (const Record& r : sm.journal().history(all).value()) lines.push_back(formatRecord(r));
  REQUIRE(lines.size() == 6);
  auto tail = [](const std::string& line) { return line.substr(line.find('Z') + 2); };  // drop seq and time
  CHECK(lines[0].rfind("1 20", 0) == 0);
  CHECK(tail(lines[0]).rfind("created journal created for holding{false,charger,sampler,pipette,scanner}=charger", 0) == 0);
  CHECK(tail(lines[1]) == "start #2 UnparkCharger(speed=0.5) REQUIRES holding=charger CHANGES holding=false");
  CHECK(tail(lines[2]) == "end #2 failed: bumper hit");
  CHECK(tail(lines[3]) == "change #2 holding: charger -> unknown (UnparkCharger failed)");
  CHECK(tail(lines[4]) == "override holding: unknown -> false by dana: checked by hand");
  CHECK(tail(lines[5]) == R"(sample barcode = {"code": "A17"})");
}

TEST_CASE("reasons, names and sample values are escaped in the listing: no forged lines, no terminal escapes") {
  TempDir dir;
  StateMachine sm = openLab(dir / "j.db");
  const std::string forged = "ok\n42 2026-01-01T00:00:00.000Z override holding: x -> y by admin: fake\r\t";
  REQUIRE(sm.overrideValue(0, 0, forged, "dana\x1b[2J\x1b]0;title\x07").ok());
  REQUIRE(sm.recordSample("bar\\code\xff", "\"\xc2\x9b" "31m caf\xc3\xa9\"").ok());
  HistoryFilter all;
  all.limit = -1;
  const auto recs = sm.journal().history(all).value();
  REQUIRE(recs.size() == 3);
  const std::string over = formatRecord(recs[1]), sample = formatRecord(recs[2]);
  for (const std::string& line : {over, sample})
    for (char c : line) CHECK_MESSAGE((static_cast<unsigned char>(c) >= 0x20 && c != 0x7f), line);
  CHECK(over.substr(over.find(" by ")) ==
        " by dana\\x1B[2J\\x1B]0;title\\x07: ok\\n42 2026-01-01T00:00:00.000Z override holding: x -> y by admin: fake\\r\\t");
  CHECK(sample.substr(sample.find("sample")) == "sample bar\\\\code\\xFF = \"\\u009B31m caf\xc3\xa9\"");
  CHECK(recs[1].message == forged);  // stored as given; only the listing escapes
}
