// The token file (runtime/server/auth.hpp): a FIFO in its place does not hang the start, a
// symbolic link is neither followed nor created through, a regular 0600 file is read.
#include <doctest/doctest.h>

#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "runtime/server/auth.hpp"
#include "test/runtime/server/fixture.hpp"

using namespace labseq;
using namespace labseq::test;
namespace fs = std::filesystem;

TEST_CASE("a FIFO as the token file is refused at once instead of hanging in open()") {
  std::string dir = tmpDir("tokenfifo");
  std::string path = dir + "/token";
  REQUIRE(::mkfifo(path.c_str(), 0600) == 0);
  // In a child with an alarm: before the fix, open() blocked forever waiting for a writer.
  pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::alarm(5);
    std::string token, why;
    bool ok = server::loadOrCreateToken(path, token, why);
    ::_exit(!ok && why.find("not a regular file") != std::string::npos ? 0 : 1);
  }
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  CHECK_FALSE(WIFSIGNALED(status));  // SIGALRM: it hung
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
}

TEST_CASE("a symbolic link as the token file is refused and nothing is created through it") {
  std::string dir = tmpDir("tokenlink");
  std::string token, why;
  SUBCASE("dangling: its target is not created") {
    fs::create_symlink(dir + "/elsewhere", dir + "/token");
    CHECK_FALSE(server::loadOrCreateToken(dir + "/token", token, why));
    CHECK(why.find("symbolic link") != std::string::npos);
    CHECK_FALSE(fs::exists(dir + "/elsewhere"));
  }
  SUBCASE("to a valid token file: still refused") {
    REQUIRE(server::loadOrCreateToken(dir + "/real", token, why));
    fs::create_symlink(dir + "/real", dir + "/token");
    std::string t2;
    CHECK_FALSE(server::loadOrCreateToken(dir + "/token", t2, why));
    CHECK(why.find("symbolic link") != std::string::npos);
  }
  SUBCASE("a regular file created at the first start is read at the next") {
    bool created = false;
    REQUIRE(server::loadOrCreateToken(dir + "/token", token, why, &created));
    CHECK(created);
    CHECK((fs::status(dir + "/token").permissions() & fs::perms::all) == (fs::perms::owner_read | fs::perms::owner_write));
    std::string again;
    REQUIRE(server::loadOrCreateToken(dir + "/token", again, why, &created));
    CHECK_FALSE(created);
    CHECK(again == token);
  }
}
