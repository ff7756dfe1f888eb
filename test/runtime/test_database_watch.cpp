// How the script database finds edits: the directory watch names what changed, and every case it
// cannot vouch for (editors' renames, new directories, symbolic links, a lost event queue, no watch
// at all) falls back to listing and stat-ing, so that no edit is missed.
#include <sys/stat.h>
#include <fcntl.h>
#include <unistd.h>

#include <fstream>

#include "test/lang/lint_helper.hpp"

using namespace labseq::test;

namespace {

const char* kA = "function A1\n  open\nend\n";
const char* kB = "function B1\n  call A1\nend\n";
const char* kC = "function C1\n  close\nend\n";

struct Fixture {
  TempDir dir;
  labseq::Database db;
  explicit Fixture(labseq::ChangeDetection detection = labseq::ChangeDetection::Watch)
      : db({dir.path()}, standardTable(), detection) {
    dir.write("a.seq", kA);
    dir.write("b.seq", kB);
    dir.write("c.seq", kC);
    REQUIRE(db.refresh());
    REQUIRE(db.stats().filesStatted == 3);
    REQUIRE_FALSE(db.stats().fromEvents);
  }
  int find(const char* name) { return db.program() ? db.program()->findFunction(name) : -2; }
  std::size_t codeSize(const char* name) {
    int i = find(name);
    REQUIRE(i >= 0);
    return db.program()->functions[i]->code.size();
  }
};

void touch(const std::string& path, long seconds) {
  struct timespec ts[2] = {{seconds, 0}, {seconds, 0}};
  REQUIRE(::utimensat(AT_FDCWD, path.c_str(), ts, 0) == 0);
}

long readLimit(const char* path) {
  std::ifstream in(path);
  long value = 0;
  in >> value;
  return value;
}

}  // namespace

TEST_CASE("nothing changed: the watch answers without listing or stat-ing a file") {
  Fixture f;
  CHECK(f.db.refresh());
  CHECK(f.db.stats().fromEvents);
  CHECK(f.db.stats().filesSeen == 3);
  CHECK(f.db.stats().filesStatted == 0);
  CHECK_FALSE(f.db.stats().changed);
}

TEST_CASE("an edit is named by the watch: only that file is stat-ed and re-read") {
  Fixture f;
  f.dir.write("c.seq", "function C1\n  open\n  close\nend\n");
  CHECK(f.db.refresh());
  CHECK(f.db.stats().fromEvents);
  CHECK(f.db.stats().filesStatted == 1);
  CHECK(f.db.stats().filesReparsed == 1);
  CHECK(f.codeSize("C1") == 3);  // open, close, ret
}

TEST_CASE("a touched file the watch names is hashed, not re-parsed") {
  Fixture f;
  touch(f.dir.file("b.seq"), 1000000);
  CHECK(f.db.refresh());
  CHECK(f.db.stats().fromEvents);
  CHECK(f.db.stats().filesStatted == 1);
  CHECK(f.db.stats().filesReparsed == 0);
  CHECK_FALSE(f.db.stats().changed);
}

TEST_CASE("a save by rename, as editors write, is seen") {
  Fixture f;
  f.dir.write("b.seq.new", "function B1\n  call C1\nend\nfunction B2\nend\n");
  REQUIRE(::rename(f.dir.file("b.seq.new").c_str(), f.dir.file("b.seq").c_str()) == 0);
  CHECK(f.db.refresh());
  CHECK_FALSE(f.db.stats().fromEvents);  // a name replaced: listed again
  CHECK(f.find("B2") >= 0);
  // The next refresh is answered by the watch again.
  CHECK(f.db.refresh());
  CHECK(f.db.stats().fromEvents);
}

TEST_CASE("files that are not scripts do not cost a listing") {
  Fixture f;
  f.dir.write("4913", "vim's probe");
  f.dir.write(".b.seq.swp", "swap");
  std::filesystem::remove(f.dir.file("4913"));
  CHECK(f.db.refresh());
  CHECK(f.db.stats().fromEvents);
  CHECK(f.db.stats().filesStatted == 0);
}

TEST_CASE("a new directory is listed and then watched") {
  Fixture f;
  std::filesystem::create_directory(f.dir.file("more"));
  f.dir.write("more/d.seq", "function D1\n  call C1\nend\n");
  CHECK(f.db.refresh());
  CHECK_FALSE(f.db.stats().fromEvents);
  CHECK(f.db.stats().fullRecheck);
  CHECK(f.find("D1") >= 0);
  f.dir.write("more/d.seq", "function D1\n  call A1\n  call C1\nend\n");
  CHECK(f.db.refresh());
  CHECK(f.db.stats().fromEvents);
  CHECK(f.db.stats().filesReparsed == 1);
  CHECK(f.codeSize("D1") == 3);
}

TEST_CASE("a removed and recreated root directory is listed again") {
  TempDir dir;
  std::filesystem::create_directory(dir.file("root"));
  dir.write("root/a.seq", kA);
  labseq::Database db({dir.file("root")}, standardTable());
  REQUIRE(db.refresh());
  std::filesystem::remove_all(dir.file("root"));
  std::filesystem::create_directory(dir.file("root"));
  dir.write("root/a.seq", "function A2\nend\n");
  CHECK(db.refresh());
  CHECK_FALSE(db.stats().fromEvents);
  CHECK(db.program()->findFunction("A2") >= 0);
  CHECK(db.program()->findFunction("A1") < 0);
}

TEST_CASE("a script reached through a symbolic link is stat-ed at every refresh") {
  TempDir outside;
  outside.write("x.seq", "function X1\n  open\nend\n");
  Fixture f;
  REQUIRE(::symlink(outside.file("x.seq").c_str(), f.dir.file("x.seq").c_str()) == 0);
  CHECK(f.db.refresh());  // the new link is a new name: a listing
  CHECK(f.find("X1") >= 0);
  CHECK(f.db.refresh());
  CHECK(f.db.stats().fromEvents);
  CHECK(f.db.stats().filesStatted == 1);  // the link, whose target no watch here sees
  outside.write("x.seq", "function X1\n  open\n  close\nend\n");
  CHECK(f.db.refresh());
  CHECK(f.db.stats().filesReparsed == 1);
  CHECK(f.codeSize("X1") == 3);
}

TEST_CASE("a lost event queue falls back to a listing, and the edit made meanwhile is seen") {
  Fixture f;
  long queue = readLimit("/proc/sys/fs/inotify/max_queued_events");
  REQUIRE(queue > 0);
  REQUIRE(queue <= 1 << 20);
  f.dir.write("c.seq", "function C1\n  open\nend\n");
  // Identical events in a row are merged by the kernel: alternate two files.
  for (long i = 0; i <= queue / 2 + 1; ++i) {
    touch(f.dir.file("a.seq"), 1000 + i);
    touch(f.dir.file("b.seq"), 1000 + i);
  }
  CHECK(f.db.refresh());
  CHECK_FALSE(f.db.stats().fromEvents);
  CHECK(f.db.stats().filesStatted == 3);
  CHECK(f.db.stats().filesReparsed == 1);
  CHECK(f.codeSize("C1") == 2);
  CHECK(f.db.refresh());
  CHECK(f.db.stats().fromEvents);
}

TEST_CASE("ChangeDetection::StatEveryFile lists and stats every file at every refresh") {
  Fixture f(labseq::ChangeDetection::StatEveryFile);
  CHECK(f.db.refresh());
  CHECK_FALSE(f.db.stats().fromEvents);
  CHECK(f.db.stats().filesStatted == 3);
  CHECK_FALSE(f.db.stats().changed);
  f.dir.write("a.seq", "function A1\n  close\n  open\nend\n");
  CHECK(f.db.refresh());
  CHECK(f.db.stats().filesReparsed == 1);
  CHECK(f.codeSize("A1") == 3);
}
