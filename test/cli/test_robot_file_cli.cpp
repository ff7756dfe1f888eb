// labseq dryrun|serve --robot FILE as processes, with a robot file that names drivers
// (docs/robot.md): the dry run refuses them (it simulates every backend), serve refuses an unpaced
// or sped-up clock for them, and serve stops before it listens when a driver cannot start.
#include <doctest/doctest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test/cli/shell.hpp"

namespace {

using cli_test::has;
using cli_test::Ran;

Ran run(const std::string& args) { return cli_test::shell(std::string(LABSEQ_BIN) + " " + args); }

// A folder of its own with a robot file whose drive is a SocketCAN interface that no kernel here has.
std::string robotFile() {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("labseq-robot-cli-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "robot.json") << R"({"format": 1, "comment": "the bench",
    "map": ")" << std::filesystem::absolute("scripts/lab.map").string() << R"(",
    "models": ")" << std::filesystem::absolute("scripts/models").string() << R"(",
    "backends": {"arm": "sim", "forcetorque": "sim", "gripper": "sim", "cameras": "sim", "lasers": "sim",
                 "drive": {"driver": "socketcan", "address": "labseqnocan0"}, "barcode": "sim", "labdevices": "sim"}})";
  return (dir / "robot.json").string();
}

}  // namespace

TEST_CASE("dryrun --robot with a driver is refused: a dry run simulates every backend") {
  const std::string file = robotFile();
  const Ran r = run("dryrun --no-progress --robot " + file);
  INFO(r.output);
  CHECK(r.exit == 2);
  CHECK(has(r, "labseq dryrun: robot file " + file + " names drivers (drive: socketcan at labseqnocan0): a dry run simulates every backend"));
  CHECK_FALSE(has(r, "dry run of"));  // nothing ran
}

TEST_CASE("serve --robot with a driver: an unpaced clock is refused; a driver that cannot start stops the start before it listens") {
  const std::string file = robotFile();
  const std::string dir = std::filesystem::path(file).parent_path().string();
  REQUIRE(run("state init --db scripts --db stdlib --journal " + dir + "/lab.journal").exit == 0);
  const std::string serve = "serve --plain --port 0 --no-sila --db scripts --db stdlib --journal " + dir + "/lab.journal --robot " + file;

  const Ran unpaced = run(serve + " --tick 0");
  INFO(unpaced.output);
  CHECK(unpaced.exit == 2);
  CHECK(has(unpaced, "names drivers (drive: socketcan at labseqnocan0): they run in real time, so run with --speed 1 and a --tick above 0"));

  const Ran r = run(serve);
  INFO(r.output);
  CHECK(r.exit == 2);
  CHECK(has(r, "labseq serve: robot file " + file + ": backend 'drive': socketcan at labseqnocan0: "));
  CHECK_FALSE(has(r, "listening"));
  std::filesystem::remove_all(dir);
}
