// labseq dryrun as a process (cli/cmd_dryrun.cpp): a function with a starting state, an unknown
// function, a refusal before anything moved, the options shared with the other commands, and the
// environment or paths that cannot be used (a TMPDIR that is not a folder, an image where no folder
// can be made).
#include <doctest/doctest.h>

#include <unistd.h>

#include <string>

#include "test/cli/shell.hpp"

namespace {

using cli_test::has;
using cli_test::Ran;

Ran dryrun(const std::string& args) { return cli_test::shell(std::string(LABSEQ_BIN) + " dryrun --no-progress " + args); }

}  // namespace

TEST_CASE("dryrun FUNCTION runs it from the declared state; --db is repeatable before or after it") {
  for (const char* args : {"UnparkCharger", "--db scripts --db stdlib UnparkCharger", "UnparkCharger --db scripts --db stdlib"}) {
    const Ran r = dryrun(args);
    INFO(args, "\n", r.output);
    CHECK(r.exit == 0);
    CHECK(has(r, "dry run of UnparkCharger on the simulated lab (fault: none, fault seed 1, seed 1)\n"));
    CHECK(has(r, "final state: holding=false "));
    CHECK(!has(r, "FAILED"));
  }
}

TEST_CASE("dryrun FUNCTION --state ATTR=VALUE starts from that state: PickTubeStorage is not refused") {
  const Ran refused = dryrun("PickTubeStorage");
  INFO(refused.output);
  CHECK(refused.exit == 1);
  CHECK(has(refused, "PickTubeStorage refused: requires holding=false, but holding is charger"));

  const Ran r = dryrun("PickTubeStorage --state holding=false --db scripts --db stdlib");
  INFO(r.output);
  CHECK(has(r, "dry run of PickTubeStorage on the simulated lab"));
  CHECK(!has(r, "refused"));
  CHECK(has(r, "  GoTo  "));  // the function's first action ran

  const Ran bad = dryrun("UnparkCharger --state holding");
  INFO(bad.output);
  CHECK(bad.exit == 2);
  CHECK(has(bad, "labseq dryrun: "));
}

TEST_CASE("dryrun of an unknown function says did you mean and exits 2, with no run text") {
  const Ran r = dryrun("UnparkChargr");
  INFO(r.output);
  CHECK(r.exit == 2);
  CHECK(r.output == "labseq dryrun: UnparkChargr refused: no function 'UnparkChargr' (did you mean 'UnparkCharger'?)\n");
}

TEST_CASE("a refusal before anything moved prints no safe stop, no speed-up and no joint margin") {
  const Ran r = dryrun("ParkCharger");
  INFO(r.output);
  CHECK(r.exit == 1);
  CHECK(has(r, "ParkCharger refused: requires holding=false, but holding is charger"));
  CHECK(!has(r, "safe stop"));
  CHECK(!has(r, "faster"));
  CHECK(!has(r, "joint margin"));
  CHECK(!has(r, "FAILED in :"));
}

TEST_CASE("a failure after nothing moved says so; a run that moved the arm reports a real joint margin") {
  // The simulated platform starts docked at the charger whatever --state says, so GoTo fails
  // before it moves anything.
  const Ran r = dryrun("PickTubeStorage --state holding=false");
  INFO(r.output);
  CHECK(r.exit == 1);
  CHECK(has(r, "FAILED in PickTubeStorage:6 > GoTo (stdlib/motions.seq:17): mobile move storage: the platform is docked at charger"));
  CHECK(has(r, "nothing had moved in this invocation.\n"));
  CHECK(!has(r, "safe stop"));
  CHECK(!has(r, "faster"));
  CHECK(!has(r, "joint margin"));
  const Ran full = dryrun("");
  INFO(full.output);
  CHECK(full.exit == 0);
  const auto at = full.output.find("arm min joint margin ");
  REQUIRE(at != std::string::npos);
  const double deg = std::stod(full.output.substr(at + 21));
  CHECK(deg > 0);
  CHECK(deg < 360);
}

TEST_CASE("a TMPDIR that is not a folder: the dry run keeps its journal in /tmp") {
  const Ran r = cli_test::shell("TMPDIR=/nonexistent/labseq " + std::string(LABSEQ_BIN) + " dryrun --no-progress UnparkCharger");
  INFO(r.output);
  CHECK(r.exit == 0);
  CHECK(has(r, "final state: holding=false "));
}

TEST_CASE("labseq vision --simulate to an image where no folder can be made says so and exits 1") {
  // the image's folder would be inside a plain file
  const std::string dir = "/tmp/labseq_test_vision_folder_" + std::to_string(::getpid());
  REQUIRE(cli_test::shell("rm -rf " + dir + " && mkdir -p " + dir + " && touch " + dir + "/file").exit == 0);
  const Ran r = cli_test::shell(std::string(LABSEQ_BIN) + " vision --simulate cedex " + dir + "/file/sub/cedex.png --out " + dir);
  INFO(r.output);
  CHECK(r.exit == 1);
  CHECK(has(r, "labseq vision: cannot make the folder " + dir + "/file/sub for the image: Not a directory"));
  cli_test::shell("rm -rf " + dir);
}
