// The incremental script database: content hash, stat shortcut, body-only recompiles,
// declaration edits, broken edits.
#include <sys/stat.h>
#include <fcntl.h>

#include <thread>

#include "lang/statecheck.hpp"
#include "test/lang/lint_helper.hpp"

using namespace labseq::test;

namespace {

void touch(const std::string& path) {
  struct stat st {};
  REQUIRE(::stat(path.c_str(), &st) == 0);
  // A later mtime and a new ctime, the same content.
  struct timespec ts[2] = {{st.st_atim.tv_sec + 5, 0}, {st.st_mtim.tv_sec + 5, 0}};
  REQUIRE(::utimensat(AT_FDCWD, path.c_str(), ts, 0) == 0);
}

const char* kA = "trsf ta = 0 0 1mm 0 0 0\nfunction A1\n  move ta\nend\nfunction A2\n  call A1\nend\n";
const char* kB = "function B1\n  move tb\nend\nfunction B2\n  call A1\nend\nfunction B3\n  open\nend\n";
const char* kC = "trsf tb = 0 0 2mm 0 0 0\nfunction C1\n  close\nend\n";

struct Fixture {
  TempDir dir;
  labseq::Database db{{dir.path()}, standardTable()};
  Fixture() {
    dir.write("a.seq", kA);
    dir.write("b.seq", kB);
    dir.write("c.seq", kC);
    REQUIRE(db.refresh());
    REQUIRE(db.stats().filesReparsed == 3);
    REQUIRE(db.stats().functionsCompiled == 6);
    REQUIRE(db.stats().fullRecheck);
  }
};

}  // namespace

TEST_CASE("nothing changed: nothing reparsed or recompiled") {
  Fixture f;
  auto before = f.db.program();
  CHECK(f.db.refresh());
  CHECK(f.db.stats().filesSeen == 3);
  CHECK(f.db.stats().filesReparsed == 0);
  CHECK(f.db.stats().functionsCompiled == 0);
  CHECK_FALSE(f.db.stats().changed);
  CHECK(f.db.program() == before);
}

TEST_CASE("an unchanged but touched file is not reparsed") {
  Fixture f;
  auto before = f.db.program();
  touch(f.dir.file("b.seq"));
  CHECK(f.db.refresh());
  CHECK(f.db.stats().filesReparsed == 0);
  CHECK(f.db.stats().functionsCompiled == 0);
  CHECK_FALSE(f.db.stats().changed);
  CHECK(f.db.program() == before);
}

TEST_CASE("a body-only edit recompiles only that file's functions") {
  Fixture f;
  auto before = f.db.program();
  f.dir.write("b.seq", "function B1\n  move tb * tb\n  open\nend\nfunction B2\n  call A1\nend\nfunction B3\n  close\nend\n");
  CHECK(f.db.refresh());
  CHECK(f.db.stats().filesReparsed == 1);
  CHECK_FALSE(f.db.stats().fullRecheck);
  CHECK(f.db.stats().functionsCompiled == 3);
  auto after = f.db.program();
  REQUIRE(after != nullptr);
  CHECK(after != before);
  int b1 = after->findFunction("B1"), a1 = after->findFunction("A1");
  REQUIRE(b1 >= 0);
  REQUIRE(a1 >= 0);
  CHECK(after->functions[b1]->code.size() == 3);  // move, open, ret
  // A function of an unchanged file is shared, not recompiled.
  CHECK(after->functions[a1] == before->functions[a1]);
}

TEST_CASE("a declaration edit triggers a full recheck") {
  Fixture f;
  SUBCASE("a transform's value") { f.dir.write("c.seq", "trsf tb = 0 0 3mm 0 0 0\nfunction C1\n  close\nend\n"); }
  SUBCASE("a new function") { f.dir.write("c.seq", std::string(kC) + "function C2\nend\n"); }
  SUBCASE("a parameter") { f.dir.write("c.seq", "trsf tb = 0 0 2mm 0 0 0\nfunction C1(d: length)\n  close\nend\n"); }
  CHECK(f.db.refresh());
  CHECK(f.db.stats().filesReparsed == 1);
  CHECK(f.db.stats().fullRecheck);
  CHECK(f.db.stats().functionsCompiled >= 6);
}

TEST_CASE("a declaration edit that breaks callers in other files is found") {
  Fixture f;
  f.dir.write("a.seq", "trsf ta = 0 0 1mm 0 0 0\nfunction A1(d: length)\n  move ta\nend\nfunction A2\n  call A1 1mm\nend\n");
  CHECK_FALSE(f.db.refresh());
  auto lines = headerLines(stripDir(formatDiags(f.db), f.dir.path()));
  CHECK_DIAGS(fromLines(lines), {"b.seq:5:8: error: function 'A1' takes 1 argument, given 0 [E-arity]"});
}

TEST_CASE("a broken edit makes program() null while lastGood() stays") {
  Fixture f;
  auto good = f.db.program();
  REQUIRE(good != nullptr);
  f.dir.write("b.seq", "function B1\n  move tb\nend\nfunction B2\n  call A1\nend\nfunction B3\n  opne\nend\n");
  CHECK_FALSE(f.db.refresh());
  CHECK(f.db.program() == nullptr);
  CHECK(f.db.lastGood() == good);
  CHECK(f.db.diagnostics().errorCount() == 1);
  // Refreshing again without an edit keeps refusing.
  CHECK_FALSE(f.db.refresh());
  CHECK(f.db.program() == nullptr);
  // Fixing it brings a new good program.
  f.dir.write("b.seq", kB);
  CHECK(f.db.refresh());
  REQUIRE(f.db.program() != nullptr);
  CHECK(f.db.lastGood() == f.db.program());
  CHECK(f.db.lastGood() != good);
}

TEST_CASE("a new file and a removed file are structure changes") {
  Fixture f;
  f.dir.write("d.seq", "function D1\n  call C1\nend\n");
  CHECK(f.db.refresh());
  CHECK(f.db.stats().fullRecheck);
  CHECK(f.db.program()->findFunction("D1") >= 0);
  std::filesystem::remove(f.dir.file("d.seq"));
  CHECK(f.db.refresh());
  CHECK(f.db.stats().fullRecheck);
  CHECK(f.db.program()->findFunction("D1") < 0);
}

TEST_CASE("an edit of the same size right after a refresh is seen (content hash, not only stat)") {
  // Filesystem timestamps are coarse (one kernel tick): an edit within the same tick as the last
  // read keeps size, inode and mtime. The database must still see it.
  TempDir dir;
  dir.write("a.seq", "function F\n  open\nend\n");
  labseq::Database db({dir.path()}, standardTable());
  REQUIRE(db.refresh());
  int missed = 0;
  for (int i = 0; i < 50; ++i) {
    dir.write("a.seq", i % 2 ? "function F\n  open\nend\n" : "function F\n  opne\nend\n");
    bool ok = db.refresh();
    if (ok != (i % 2 == 1)) ++missed;
  }
  CHECK(missed == 0);
}

TEST_CASE("an overlay replaces the file's text until it is cleared, re-checked like an edit") {
  Fixture f;
  const std::string b = f.dir.file("b.seq");
  f.db.setOverlay(b, "function B1\n  move tb\nend\nfunction B2\n  call A1\nend\nfunction B3\n  opne\nend\n");
  CHECK_FALSE(f.db.refresh());
  CHECK(f.db.stats().filesReparsed == 1);
  CHECK_FALSE(f.db.stats().fullRecheck);
  CHECK(stripDir(formatDiags(f.db), f.dir.path()).find("b.seq:8:3: error: unknown command 'opne'") != std::string::npos);
  // The file on disk is untouched, and an edit on disk does not replace the overlay.
  f.dir.write("b.seq", std::string(kB) + "# saved\n");
  CHECK_FALSE(f.db.refresh());
  // A new overlay text is seen without any change on disk.
  f.db.setOverlay(b, kB);
  CHECK(f.db.refresh());
  CHECK(f.db.stats().filesReparsed == 1);
  f.db.setOverlay(b, std::string(kB) + "function B4\n  close\nend\n");
  CHECK(f.db.refresh());
  CHECK(f.db.stats().fullRecheck);
  CHECK(f.db.program()->findFunction("B4") >= 0);
  // Cleared: the disk's text again.
  f.db.clearOverlay(b);
  CHECK(f.db.refresh());
  CHECK(f.db.program()->findFunction("B4") < 0);
  CHECK(f.db.sources().file(1)->text() == std::string(kB) + "# saved\n");
}

TEST_CASE("an overlay for a path outside the database is not read") {
  Fixture f;
  f.db.setOverlay(f.dir.path() + "/elsewhere.txt", "function X\n  opne\nend\n");
  CHECK(f.db.refresh());
  CHECK(f.db.stats().filesReparsed == 0);
  CHECK(f.db.program()->findFunction("X") < 0);
}

TEST_CASE("a broken edit and its repair: the state checker's findings are those of a fresh check") {
  const std::string decls = std::string(kDecls);
  const std::string pick = "function Pick\n  checkstate REQUIRES gripper=empty CHANGES gripper=nunc\n  close\nend\n";
  const std::string place = "function Place\n  checkstate REQUIRES gripper=nunc CHANGES gripper=empty\n  open\nend\n";
  TempDir dir;
  dir.write("decl.seq", decls);
  dir.write("pick.seq", pick);
  dir.write("place.seq", place);
  dir.write("seq.seq", "function Seq\n  call Pick\n  call Place\nend\n");
  labseq::Database db({dir.path()}, standardTable());
  db.setAnalysis(labseq::lang::checkStateMachine);
  REQUIRE(db.refresh());
  auto fresh = [&] {
    labseq::Database other({dir.path()}, standardTable());
    other.setAnalysis(labseq::lang::checkStateMachine);
    other.refresh();
    return stripDir(formatDiags(other), dir.path());
  };
  // Break Pick, then repair it with another rule: Seq's second call now fails.
  dir.write("pick.seq", "function Pick\n  checkstate REQUIRES gripper=empty CHANGES gripper=nunc\n  clsoe\nend\n");
  CHECK_FALSE(db.refresh());
  CHECK_FALSE(db.stats().fullRecheck);
  dir.write("place.seq", "function Place\n  checkstate REQUIRES gripper=nunc CHANGES gripper=empty\n  open\n  open\nend\n");
  CHECK_FALSE(db.refresh());  // another file edited while Pick is still broken
  dir.write("pick.seq", "function Pick\n  checkstate REQUIRES gripper=empty CHANGES gripper=cedex\n  close\nend\n");
  CHECK_FALSE(db.refresh());
  CHECK_FALSE(db.stats().fullRecheck);
  std::string text = stripDir(formatDiags(db), dir.path());
  CHECK(text.find("seq.seq:3:3: error:") != std::string::npos);
  CHECK(text == fresh());
  // Broken again, and repaired as it was: the finding stays, as a fresh check finds it.
  dir.write("pick.seq", "function Pick\n  checkstate REQUIRES gripper=empty CHANGES gripper=cedex\n  clsoe\nend\n");
  CHECK_FALSE(db.refresh());
  dir.write("pick.seq", "function Pick\n  checkstate REQUIRES gripper=empty CHANGES gripper=cedex\n  close\nend\n");
  CHECK_FALSE(db.refresh());
  CHECK(stripDir(formatDiags(db), dir.path()) == fresh());
  // The first rule again: clean.
  dir.write("pick.seq", pick);
  CHECK(db.refresh());
  CHECK(stripDir(formatDiags(db), dir.path()) == fresh());
}

TEST_CASE("a call that a broken function adds is seen by the recursion check") {
  TempDir dir;
  dir.write("a.seq", "function A\n  call B\nend\n");
  dir.write("b.seq", "function B\n  open\nend\n");
  labseq::Database db({dir.path()}, standardTable());
  REQUIRE(db.refresh());
  dir.write("b.seq", "function B\n  call A\n  opne\nend\n");
  CHECK_FALSE(db.refresh());
  std::string text = stripDir(formatDiags(db), dir.path());
  CHECK(text.find("E-recursion") != std::string::npos);
  dir.write("b.seq", "function B\n  open\nend\n");
  CHECK(db.refresh());
  CHECK(db.diagnostics().all().empty());
}
