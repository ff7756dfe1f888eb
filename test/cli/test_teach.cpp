// labseq teach as a process: it never silently replaces a model (the shipped scripts/models/*.model).
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test/cli/shell.hpp"

namespace {

namespace fs = std::filesystem;

using cli_test::Ran;

// Runs a shell command in `dir`.
Ran shell(const fs::path& dir, const std::string& command) { return cli_test::run("cd '" + dir.string() + "' && " + command); }

// Runs `args` with the labseq program in `dir`, stdin not a terminal.
Ran labseq(const fs::path& dir, const std::string& args) { return shell(dir, LABSEQ_BIN " " + args + " </dev/null"); }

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

TEST_CASE("at a terminal teach asks before it replaces a model") {
  const fs::path dir = fs::temp_directory_path() / "labseq_test_teach_ask";
  fs::remove_all(dir);
  fs::create_directories(dir / "scripts");
  fs::copy("scripts/models", dir / "scripts/models", fs::copy_options::recursive);
  const fs::path shipped = dir / "scripts/models/cedex.model";
  const std::string before = "# the shipped model\n" + readFile(shipped);
  std::ofstream(shipped) << before;
  REQUIRE(labseq(dir, "vision --simulate cedex cedex.png --out vision").exit == 0);
  REQUIRE_MESSAGE(shell(dir, "command -v script").exit == 0, "util-linux's script (the test's terminal) is not installed");
  // script(1) runs teach on a pseudo-terminal and types the answer
  auto answer = [&](const char* reply) {
    return shell(dir, "printf '" + std::string(reply) + "\\n' | script -qec '" LABSEQ_BIN " teach cedex cedex.png' /dev/null");
  };
  Ran no = answer("n");
  CHECK(no.exit == 1);
  CHECK(no.output.find("labseq teach: scripts/models/cedex.model exists; replace it? [y/N] ") != std::string::npos);
  CHECK(no.output.find("exists and was not replaced") != std::string::npos);
  CHECK(readFile(shipped) == before);
  Ran yes = answer("y");
  CHECK(yes.exit == 0);
  CHECK(yes.output.find(" -> scripts/models/cedex.model (replaced the previous model)") != std::string::npos);
  CHECK(readFile(shipped) != before);
}
