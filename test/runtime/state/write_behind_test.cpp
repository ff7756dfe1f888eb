// The journal written behind (StateMachine::writeBehind): the same records as written through, in
// the same order and with the same seqs; the values change at once; a failed commit is reported by
// flushed(), puts the values back to what a restart would recover and stops every later write.
#include <doctest/doctest.h>

#include "test/runtime/state/failing_vfs.hpp"
#include "test/runtime/state/lab_schema.hpp"
#include "test/runtime/state/test_util.hpp"

using namespace labseq::state;
using labseq::ErrorCode;
using testing::Fault;
using testing::TempDir;
using testing::conds;
using testing::Armed;

namespace {

StateMachine create(const std::filesystem::path& p) {
  auto sm = StateMachine::create(p, testing::labSchema());
  REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  return std::move(*sm);
}

std::vector<Record> everything(StateMachine& sm) {
  HistoryFilter f;
  f.limit = -1;
  return sm.history(f).value();
}

// One of each write; returns the ids and seqs the machine answered.
std::vector<Seq> workload(StateMachine& sm) {
  const Schema& s = sm.schema();
  std::vector<Seq> answered;
  auto a = sm.begin("UnparkCharger", "", conds(s, "holding=charger"), conds(s, "holding=false"));
  REQUIRE(a.ok());
  answered.push_back(*a);
  REQUIRE(sm.complete(*a).ok());
  CHECK(sm.value(0) == 0);  // false at once, in both modes
  auto refused = sm.begin("ParkCharger", "", conds(s, "holding=charger"), conds(s, "holding=false"));
  CHECK(refused.error().code == ErrorCode::Refused);
  auto b = sm.begin("HoldTube", "rack", conds(s, "holding=false"), conds(s, "gripper=nunc"));
  REQUIRE(b.ok());
  answered.push_back(*b);
  REQUIRE(sm.fail(*b, "slipped").ok());
  REQUIRE(sm.overrideValue(1, 0, "seen empty", "tech").ok());
  auto sample = sm.recordSample("barcode", "\"A123\"");
  REQUIRE(sample.ok());
  answered.push_back(*sample);
  return answered;
}


}  // namespace

TEST_CASE("written behind: the same records, seqs and values as written through") {
  TempDir dir;
  StateMachine through = create(dir / "through.db");
  StateMachine behind = create(dir / "behind.db");
  behind.writeBehind();
  const auto seqsThrough = workload(through);
  const auto seqsBehind = workload(behind);
  CHECK(seqsBehind == seqsThrough);
  REQUIRE(behind.waitFlushed().ok());
  CHECK(behind.flushed() == StateMachine::Flush::Done);
  CHECK(std::vector<Value>(behind.values().begin(), behind.values().end()) ==
        std::vector<Value>(through.values().begin(), through.values().end()));
  const auto a = everything(through), b = everything(behind);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CAPTURE(i);
    CHECK(b[i].seq == a[i].seq);
    CHECK(b[i].kind == a[i].kind);
    CHECK(b[i].invocation == a[i].invocation);
    CHECK(b[i].attribute == a[i].attribute);
    CHECK(b[i].newValue == a[i].newValue);
    CHECK(b[i].outcome == a[i].outcome);
  }
  // Reopened, the behind journal holds the state it answered.
  const std::vector<Value> answered(behind.values().begin(), behind.values().end());
  behind = create(dir / "other.db");  // closes behind.db (its writer writes what is queued first)
  auto again = StateMachine::open(dir / "behind.db", testing::labSchema());
  REQUIRE_MESSAGE(again.ok(), again.error().message);
  CHECK(std::vector<Value>(again->values().begin(), again->values().end()) == answered);
}

TEST_CASE("written behind: a failed commit stops the journal, the values go back to what it holds") {
  testing::installFailingVfs();
  TempDir dir;
  const auto p = dir / "j.db";
  {
    StateMachine sm = create(p);
    sm.writeBehind();
    const Schema& s = sm.schema();
    auto id = sm.begin("UnparkCharger", "", conds(s, "holding=charger"), conds(s, "holding=false"));
    REQUIRE(id.ok());
    REQUIRE(sm.waitFlushed().ok());
    const_cast<Journal&>(sm.journal()).setLog([](const std::string&) {});
    {
      Armed armed(Fault::DiskFull, 0);
      REQUIRE(sm.complete(*id).ok());  // handed over: the disk is not asked yet
      CHECK(sm.value(0) == 0);         // false, as promised to whoever acts next...
      auto flushed = sm.waitFlushed();  // ...who asks first
      REQUIRE_FALSE(flushed.ok());
      CHECK(flushed.error().code == ErrorCode::Io);
      CHECK_MESSAGE(flushed.error().message.find("database or disk is full") != std::string::npos, flushed.error().message);
    }
    CHECK(sm.flushed() == StateMachine::Flush::Failed);
    // What a restart recovers: the journal holds UnparkCharger started and not ended.
    CHECK(sm.value(0) == kUnknown);
    CHECK(sm.value(1) == 0);  // gripper: empty, untouched
    CHECK(sm.failure().find("database or disk is full") != std::string::npos);
    // Every later write is refused at once, with the first failure, even with the disk back.
    auto set = sm.overrideValue(0, 0, "x", "op");
    REQUIRE_FALSE(set.ok());
    CHECK(set.error().code == ErrorCode::Io);
    CHECK(set.error().message.find("database or disk is full") != std::string::npos);
    CHECK(sm.value(0) == kUnknown);
    CHECK(sm.recordSample("k", "1").error().code == ErrorCode::Io);
  }
  // The start is there, its end is not: closed as interrupted, its CHANGES unknown.
  auto again = StateMachine::open(p, testing::labSchema());
  REQUIRE_MESSAGE(again.ok(), again.error().message);
  CHECK(again->interruptedAtOpen().size() == 1);
  CHECK(again->value(0) == kUnknown);
}

TEST_CASE("written behind: a machine moved while writing goes on writing to its journal") {
  TempDir dir;
  StateMachine first = create(dir / "j.db");
  first.writeBehind();
  const Schema& s = first.schema();
  auto id = first.begin("UnparkCharger", "", conds(s, "holding=charger"), conds(s, "holding=false"));
  REQUIRE(id.ok());
  StateMachine moved(std::move(first));
  REQUIRE(moved.complete(*id).ok());
  REQUIRE(moved.waitFlushed().ok());
  const auto recs = everything(moved);
  REQUIRE(recs.size() == 4);  // created, start, end, change
  CHECK(recs[2].kind == RecordKind::End);
  CHECK(recs[3].newValue == "false");
}
