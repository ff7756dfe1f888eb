// The journal is the file, not its path: links cannot split it, a planted symlink is not followed,
// a journal deleted or replaced while in use stops the writer, readers never lock nor recover.
#include <doctest/doctest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "test/runtime/state/lab_schema.hpp"
#include "test/runtime/state/test_util.hpp"

using namespace labseq::state;
using labseq::Error;
using labseq::ErrorCode;
using testing::TempDir;
using testing::conds;

namespace {

StateMachine created(const std::filesystem::path& p) {
  auto sm = StateMachine::create(p, testing::labSchema());
  REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  return std::move(*sm);
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("a second writer through a hard link or a symbolic link meets the same lock") {
  TempDir dir;
  StateMachine a = created(dir / "j.db");
  std::filesystem::create_symlink(dir / "j.db", dir / "sym.db");
  auto viaSymlink = StateMachine::open(dir / "sym.db", testing::labSchema());
  REQUIRE_FALSE(viaSymlink.ok());
  CHECK(viaSymlink.error().code == ErrorCode::InUse);
  CHECK_MESSAGE(contains(viaSymlink.error().message, "is in use by another writer"), viaSymlink.error().message);

  REQUIRE(::link((dir / "j.db").c_str(), (dir / "hard.db").c_str()) == 0);
  auto viaHardLink = StateMachine::open(dir / "hard.db", testing::labSchema());
  REQUIRE_FALSE(viaHardLink.ok());
  CHECK(viaHardLink.error().code == ErrorCode::InUse);
  REQUIRE(a.overrideValue(0, 0, "still the only writer", "test").ok());

  // A reader through the second name is refused: it would read another -wal file.
  const auto reader = Journal::open(dir / "hard.db", testing::labSchema(), Access::ReadOnly);
  REQUIRE_FALSE(reader.ok());
  CHECK(reader.error().code == ErrorCode::Invalid);
  CHECK_MESSAGE(contains(reader.error().message, "has 2 hard links"), reader.error().message);
}

TEST_CASE("with no writer, a journal reached through a symlink is the target file; two names are refused") {
  TempDir dir;
  { created(dir / "j.db"); }
  std::filesystem::create_directory(dir / "other");
  std::filesystem::create_symlink(dir / "j.db", dir / "other" / "link.db");
  {
    auto viaLink = StateMachine::open(dir / "other" / "link.db", testing::labSchema());
    REQUIRE_MESSAGE(viaLink.ok(), viaLink.error().message);
    REQUIRE(viaLink->overrideValue(0, 3, "through the link", "test").ok());
  }
  CHECK_FALSE(std::filesystem::exists(dir / "other" / "link.db.watermark"));  // beside the target, not the link
  CHECK(StateMachine::open(dir / "j.db", testing::labSchema())->value(0) == 3);

  REQUIRE(::link((dir / "j.db").c_str(), (dir / "hard.db").c_str()) == 0);
  for (const char* name : {"j.db", "hard.db"}) {
    auto sm = StateMachine::open(dir / name, testing::labSchema());
    REQUIRE_FALSE(sm.ok());
    CHECK(sm.error().code == ErrorCode::Invalid);
    CHECK_MESSAGE(contains(sm.error().message, "has 2 hard links: a journal must have one name"), sm.error().message);
  }
}

TEST_CASE("no lock file is created: a planted <journal>.lock symlink is never followed") {
  TempDir dir;
  const auto victim = dir / "victim";
  std::filesystem::create_symlink(victim, dir / "j.db.lock");
  {
    StateMachine sm = created(dir / "j.db");
    REQUIRE(sm.overrideValue(0, 0, "x", "test").ok());
  }
  REQUIRE(StateMachine::open(dir / "j.db", testing::labSchema()).ok());
  CHECK_FALSE(std::filesystem::exists(victim));

  // A watermark replaced by a symlink is refused, not written through.
  std::filesystem::rename(dir / "j.db.watermark", dir / "saved.watermark");
  std::filesystem::create_symlink(dir / "saved.watermark", dir / "j.db.watermark");
  auto sm = StateMachine::open(dir / "j.db", testing::labSchema());
  REQUIRE_FALSE(sm.ok());
  CHECK_MESSAGE(contains(sm.error().message, "is a symbolic link: refused"), sm.error().message);
}

TEST_CASE("a journal deleted while in use stops the writer at its next commit with a clear error") {
  TempDir dir;
  const auto p = dir / "j.db";
  {
    StateMachine sm = created(p);
    const Schema& s = sm.schema();
    auto id = sm.begin("UnparkCharger", "", conds(s, "holding=charger"), conds(s, "holding=false"));
    REQUIRE(id.ok());
    std::vector<std::string> logged;
    const_cast<Journal&>(sm.journal()).setLog([&](const std::string& line) { logged.push_back(line); });
    std::filesystem::remove(p);
    auto end = sm.complete(*id);  // the end record is not acknowledged
    REQUIRE_FALSE(end.ok());
    CHECK(end.error().code == ErrorCode::Io);
    CHECK(end.error().message == "journal " + p.string() + ": was deleted while in use; nothing was written");
    REQUIRE(logged.size() == 1);
    CHECK(contains(logged[0], "was deleted while in use"));
    CHECK(sm.value(0) == 1);  // still charger in memory: nothing was committed
    auto set = sm.overrideValue(0, 3, "after the deletion", "test");
    REQUIRE_FALSE(set.ok());
    CHECK(set.error().code == ErrorCode::Io);
    CHECK(contains(set.error().message, "refusing to write after an earlier failure"));
    CHECK(logged.size() == 1);  // logged once, when the journal stopped
  }
  auto reopened = StateMachine::open(p, testing::labSchema());
  REQUIRE_FALSE(reopened.ok());
  CHECK(reopened.error().code == ErrorCode::NotFound);
  CHECK_MESSAGE(contains(reopened.error().message, "is still there: the journal was deleted or moved"), reopened.error().message);
  // The watermark outlives it: `state init` will not silently start a new history here.
  auto again = StateMachine::create(p, testing::labSchema());
  REQUIRE_FALSE(again.ok());
  CHECK_MESSAGE(contains(again.error().message, "of an earlier journal at this path"), again.error().message);
}

TEST_CASE("a journal replaced by another file while in use stops the writer") {
  TempDir dir;
  const auto p = dir / "j.db";
  { created(dir / "other.db"); }
  StateMachine sm = created(p);
  std::filesystem::rename(dir / "other.db", p);
  auto r = sm.overrideValue(0, 0, "x", "test");
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == ErrorCode::Io);
  CHECK(r.error().message == "journal " + p.string() + ": was replaced by another file while in use; nothing was written");
}

TEST_CASE("readers take no lock and never recover: the next writer still finds the interrupted invocation") {
  TempDir dir;
  const auto p = dir / "j.db";
  {
    StateMachine sm = created(p);
    const Schema& s = sm.schema();
    REQUIRE(sm.begin("UnparkCharger", "", conds(s, "holding=charger"), conds(s, "holding=false")).ok());
    // a reader beside the live writer
    auto reader = Journal::open(p, testing::labSchema(), Access::ReadOnly);
    REQUIRE_MESSAGE(reader.ok(), reader.error().message);
    CHECK(reader->openInvocations().value().size() == 1);
  }  // the writer dies mid-function
  for (int i = 0; i < 3; ++i) {
    auto reader = Journal::open(p, testing::labSchema(), Access::ReadOnly);
    REQUIRE_MESSAGE(reader.ok(), reader.error().message);
    CHECK(reader->loss().empty());
    CHECK(reader->openInvocations().value().size() == 1);
    CHECK(reader->loadSnapshot().value()[0] == 1);
  }
  auto sm = StateMachine::open(p, testing::labSchema());
  REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  REQUIRE(sm->interruptedAtOpen().size() == 1);
  CHECK(sm->interruptedAtOpen()[0].function == "UnparkCharger");
}

TEST_CASE("a FIFO or a directory in place of the journal or its watermark is refused without hanging") {
  TempDir dir;
  REQUIRE(::mkfifo((dir / "fifo.db").c_str(), 0600) == 0);
  auto sm = StateMachine::open(dir / "fifo.db", testing::labSchema());
  REQUIRE_FALSE(sm.ok());
  CHECK(sm.error().message == "journal " + (dir / "fifo.db").string() + ": is not a regular file");
  { created(dir / "j.db"); }
  std::filesystem::remove(dir / "j.db.watermark");
  REQUIRE(::mkfifo((dir / "j.db.watermark").c_str(), 0600) == 0);
  auto w = StateMachine::open(dir / "j.db", testing::labSchema());
  REQUIRE_FALSE(w.ok());
  CHECK_MESSAGE(contains(w.error().message, "is not a regular file"), w.error().message);
}

TEST_CASE("planted -wal and -shm symlinks are not followed") {
  TempDir dir;
  { created(dir / "j.db"); }  // closed: its -wal and -shm are gone
  const auto victim = dir / "victim";
  std::filesystem::create_symlink(victim, dir / "j.db-wal");
  std::filesystem::create_symlink(dir / "victim-shm", dir / "j.db-shm");
  {
    auto sm = StateMachine::open(dir / "j.db", testing::labSchema());  // refused, or writes beside
    if (sm.ok()) (void)sm->overrideValue(0, 0, "x", "test");
  }
  CHECK_FALSE(std::filesystem::exists(victim));
  CHECK_FALSE(std::filesystem::exists(dir / "victim-shm"));
}
