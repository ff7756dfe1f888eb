// `labseq fmt` as a process: --check's exit codes and the files it names, --diff's lines, rewriting in place
// (permissions kept, folders walked), and the errors that exit 2 with file:line: a file that does
// not parse, a path that does not exist.
#include <doctest/doctest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Dir {
  fs::path path;
  Dir() {
    char tmpl[] = "/tmp/labseq_fmt_XXXXXX";
    REQUIRE(::mkdtemp(tmpl) != nullptr);
    path = tmpl;
  }
  ~Dir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  void write(const std::string& name, const std::string& text) const {
    fs::create_directories((path / name).parent_path());
    std::ofstream(path / name, std::ios::binary) << text;
  }
  std::string read(const std::string& name) const {
    std::ifstream in(path / name, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
};

struct Run {
  int status = -1;
  std::string out, err;
};

// Runs `labseq fmt ARGS` in `dir`.
Run fmt(const Dir& dir, const std::string& args) {
  const std::string cmd = "cd '" + dir.path.string() + "' && '" LABSEQ_BIN "' fmt " + args + " >stdout.txt 2>stderr.txt";
  const int raw = std::system(cmd.c_str());
  Run r;
  REQUIRE(WIFEXITED(raw));
  r.status = WEXITSTATUS(raw);
  r.out = dir.read("stdout.txt");
  r.err = dir.read("stderr.txt");
  return r;
}

const char* kClean = "function F\n  open  # grip\n  close\nend\n";
const char* kMessy = "function F\n\topen # grip\r\n    close   \nend\n\n";

}  // namespace

TEST_CASE("labseq fmt --check exits 0 on formatted files and 1 naming the files that would change") {
  Dir dir;
  dir.write("clean.seq", kClean);
  Run clean = fmt(dir, "--check clean.seq");
  CHECK(clean.status == 0);
  CHECK(clean.out.empty());
  CHECK(clean.err == "1 files, 0 would be reformatted\n");

  dir.write("lib/messy.seq", kMessy);
  dir.write("lib/notes.txt", "not a script \t \n");
  Run messy = fmt(dir, "--check clean.seq lib");
  CHECK(messy.status == 1);
  CHECK(messy.out == "lib/messy.seq\n");
  CHECK(messy.err == "2 files, 1 would be reformatted\n");
  CHECK(dir.read("lib/messy.seq") == kMessy);  // --check changes nothing

  Run diff = fmt(dir, "--diff clean.seq lib/messy.seq");
  CHECK(diff.status == 1);
  CHECK(diff.out ==
        "lib/messy.seq:2\n-\topen # grip\\x0d\n+  open  # grip\n"
        "lib/messy.seq:3\n-    close   \n+  close\n"
        "lib/messy.seq:5\n-\n");
  CHECK(dir.read("lib/messy.seq") == kMessy);  // nor does --diff
}

TEST_CASE("labseq fmt rewrites the files in place, keeping their permissions") {
  Dir dir;
  dir.write("lib/messy.seq", kMessy);
  dir.write("lib/clean.seq", kClean);
  ::chmod((dir.path / "lib/messy.seq").c_str(), 0640);
  Run r = fmt(dir, "lib");
  CHECK(r.status == 0);
  CHECK(r.err == "2 files, 1 reformatted\n");
  CHECK(dir.read("lib/messy.seq") == kClean);
  struct stat st {};
  REQUIRE(::stat((dir.path / "lib/messy.seq").c_str(), &st) == 0);
  CHECK((st.st_mode & 07777) == 0640);
  std::size_t entries = 0;
  for (auto& e : fs::directory_iterator(dir.path / "lib")) entries += e.is_regular_file();
  CHECK(entries == 2);  // no temporary file left behind
  CHECK(fmt(dir, "--check lib").status == 0);
}

TEST_CASE("labseq fmt exits 2 with file:line for a file that does not parse or a path that does not exist") {
  Dir dir;
  dir.write("bad.seq", "function F\n  open\n  move a *\nend\n");
  dir.write("messy.seq", kMessy);
  Run bad = fmt(dir, "bad.seq messy.seq missing.seq");
  CHECK(bad.status == 2);
  CHECK(bad.out.empty());
  CHECK(bad.err ==
        "missing.seq: error: no such file or folder\n"
        "bad.seq:3:11: error: syntax error, unexpected end of line, expecting name [E-syntax]\n"
        "2 files, 1 reformatted\n");
  CHECK(dir.read("bad.seq") == "function F\n  open\n  move a *\nend\n");  // left as it is
  CHECK(dir.read("messy.seq") == kClean);                                  // the others still formatted
}
