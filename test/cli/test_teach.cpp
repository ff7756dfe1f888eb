// labseq teach as a process: it never silently replaces a model (the shipped scripts/models/*.model).
#include <doctest/doctest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct Ran {
  int exit = -1;
  std::string output;  // stdout and stderr
};

// Runs `args` with the labseq program in `dir`, stdin not a terminal.
Ran labseq(const fs::path& dir, const std::string& args) {
  const std::string cmd = "cd '" + dir.string() + "' && " LABSEQ_BIN " " + args + " </dev/null 2>&1";
  Ran r;
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = ::pclose(p);
  r.exit = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("teach refuses to replace an existing model without --force, and writes where the user says") {
  const fs::path dir = fs::temp_directory_path() / "labseq_test_teach";
  fs::remove_all(dir);
  fs::create_directories(dir / "scripts");
  fs::copy("scripts/models", dir / "scripts/models", fs::copy_options::recursive);
  const fs::path shipped = dir / "scripts/models/cedex.model";
  const std::string before = "# the shipped model\n" + readFile(shipped);
  std::ofstream(shipped) << before;
  Ran img = labseq(dir, "vision --simulate cedex cedex.png --out vision");
  REQUIRE_MESSAGE(img.exit == 0, img.output);

  Ran refused = labseq(dir, "teach cedex cedex.png");
  CHECK(refused.exit == 1);
  CHECK(refused.output ==
        "labseq teach: scripts/models/cedex.model exists and was not replaced; write elsewhere with --out FILE or --models DIR, or replace it "
        "with --force\n");
  CHECK(readFile(shipped) == before);

  Ran elsewhere = labseq(dir, "teach cedex cedex.png --out mine/cedex.model");
  CHECK(elsewhere.exit == 0);
  CHECK(elsewhere.output.rfind("taught cedex: ", 0) == 0);
  CHECK(elsewhere.output.find(" -> mine/cedex.model\n") != std::string::npos);
  CHECK(readFile(dir / "mine/cedex.model").find("model cedex") != std::string::npos);
  CHECK(readFile(shipped) == before);

  Ran again = labseq(dir, "teach cedex cedex.png --out mine/cedex.model");
  CHECK(again.exit == 1);
  CHECK(again.output.find("mine/cedex.model exists and was not replaced") != std::string::npos);

  Ran forced = labseq(dir, "teach cedex cedex.png --force");
  CHECK(forced.exit == 0);
  CHECK(forced.output.find(" -> scripts/models/cedex.model (replaced the previous model)\n") != std::string::npos);
  CHECK(readFile(shipped) == readFile(dir / "mine/cedex.model"));
}
