// I/O faults in every journal write: disk full and failing fsync through an SQLite VFS shim (the
// way SQLite's own tests inject I/O errors), and a real full disk on a small tmpfs when the test
// may mount one. Each failure is ErrorCode::Io with the reason, is logged once, stops the journal,
// and the next open finds a sound journal that holds every acknowledged commit.
#include <doctest/doctest.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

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

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }


// Every kind of journal write, each failing at its first write: the error and what remains.
void everyWriteFails(Fault fault, const char* sqliteWhy) {
  testing::installFailingVfs();
  TempDir dir;
  const auto p = dir / "j.db";
  auto sm = StateMachine::create(p, testing::labSchema());
  REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  const Schema& s = sm->schema();
  auto id = sm->begin("UnparkCharger", "", conds(s, "holding=charger"), conds(s, "holding=false"));
  REQUIRE(id.ok());
  const Seq acked = sm->journal().lastSeq();
  std::vector<std::string> logged;
  const_cast<Journal&>(sm->journal()).setLog([&](const std::string& line) { logged.push_back(line); });
  {
    Armed armed(fault, 0);
    auto end = sm->complete(*id);  // a failed end record is reported, not ignored
    REQUIRE_FALSE(end.ok());
    CHECK(end.error().code == ErrorCode::Io);
    CHECK_MESSAGE(contains(end.error().message, "journal " + p.string() + ": "), end.error().message);
    CHECK_MESSAGE(contains(end.error().message, sqliteWhy), end.error().message);
    CHECK(testing::faultsInjected() > 0);
    CHECK(sm->value(0) == 1);  // charger: the CHANGES were not applied
    REQUIRE(logged.size() == 1);
    CHECK(contains(logged[0], sqliteWhy));
    CHECK(contains(logged[0], "the journal refuses further writes"));
  }
  // Stopped: later writes of every kind are refused with the first failure, even with the disk back.
  auto set = sm->overrideValue(0, 0, "x", "op");
  CHECK(set.error().code == ErrorCode::Io);
  CHECK(contains(set.error().message, sqliteWhy));
  CHECK(sm->recordSample("k", "1").error().code == ErrorCode::Io);
  CHECK(sm->begin("F", "", {}, {}).error().code == ErrorCode::Io);
  CHECK(logged.size() == 1);
  sm = labseq::Error{ErrorCode::Invalid, "closed"};

  auto again = StateMachine::open(p, testing::labSchema());
  REQUIRE_MESSAGE(again.ok(), again.error().message);
  CHECK(again->journal().lastSeq() >= acked);
  const auto raw = testing::readRaw(p, testing::initialByName(testing::labSchema()));
  CHECK(raw.integrity == "ok");
  CHECK(raw.contiguous());
  CHECK(raw.snapshot == raw.replayed);
}

}  // namespace

TEST_CASE("disk full in a journal write: ErrorCode::Io with the reason, logged once, the journal stops") {
  everyWriteFails(Fault::DiskFull, "database or disk is full");
}

TEST_CASE("a failing fsync in a journal write: ErrorCode::Io, logged once, the journal stops") {
  everyWriteFails(Fault::SyncFails, "disk I/O error");
}

TEST_CASE("disk full at each write of a longer run: every acknowledged commit survives, nothing else changes") {
  testing::installFailingVfs();
  TempDir dir;
  int failures = 0;
  for (int okWrites = 0; okWrites < 24; okWrites += 3) {
    const auto p = dir / ("j" + std::to_string(okWrites) + ".db");
    Seq acked = 0;
    {
      auto sm = StateMachine::create(p, testing::labSchema());
      REQUIRE_MESSAGE(sm.ok(), sm.error().message);
      acked = sm->journal().lastSeq();
      Armed armed(Fault::DiskFull, okWrites);
      for (int i = 0; i < 40; ++i) {
        auto r = sm->overrideValue(4, static_cast<Value>(i % 2), "toggle", "op");
        if (!r) {
          CHECK(r.error().code == ErrorCode::Io);
          ++failures;
          break;
        }
        acked = sm->journal().lastSeq();
      }
    }
    auto sm = StateMachine::open(p, testing::labSchema());
    REQUIRE_MESSAGE(sm.ok(), sm.error().message);
    CHECK(sm->journal().lastSeq() == acked);  // a failed write is rolled back, not half there
  }
  CHECK(failures == 8);
}

TEST_CASE("a real full disk: a small tmpfs (when this test may mount one)") {
  TempDir dir;
  const auto mnt = dir / "tmpfs";
  std::filesystem::create_directory(mnt);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // A private mount namespace: the tmpfs vanishes with this child.
    if (::unshare(CLONE_NEWNS) != 0 || ::mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
        ::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=192k") != 0)
      ::_exit(77);
    const auto p = mnt / "j.db";
    testing::writeBytes(mnt / "filler", std::string(48 * 1024, 'f'));  // deleted to make room for the reopen
    auto sm = StateMachine::create(p, testing::labSchema());
    if (!sm) ::_exit(10);
    Seq acked = 0;
    bool sawFull = false;
    for (int i = 0; i < 5000 && !sawFull; ++i) {
      auto r = sm->recordSample("pad", "{\"pad\": \"" + std::string(900, 'x') + "\"}");
      if (r) acked = *r;
      else sawFull = r.error().code == ErrorCode::Io && contains(r.error().message, "disk is full");
      if (!r && !sawFull) ::_exit(11);
    }
    if (!sawFull) ::_exit(12);
    sm = labseq::Error{ErrorCode::Invalid, "closed"};
    std::filesystem::remove(mnt / "filler");
    auto again = StateMachine::open(p, testing::labSchema());
    if (!again) ::_exit(13);
    ::_exit(again->journal().lastSeq() == acked ? 0 : 14);
  }
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 77) {
    MESSAGE("cannot mount a tmpfs here (needs CAP_SYS_ADMIN in a private mount namespace): covered by the VFS shim only");
    return;
  }
  CHECK_MESSAGE(WEXITSTATUS(status) == 0, "child exit " << WEXITSTATUS(status)
                                                        << " (10 create, 11 other error, 12 never full, 13 reopen, 14 lost)");
}
