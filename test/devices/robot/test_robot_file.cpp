// The robot file (docs/robot.md): every backend named, `sim` or a driver with its address.
#include <doctest/doctest.h>

#include <string>

#include "devices/robot/robot_file.hpp"

using namespace labseq::robot;

namespace {

const char* kAllSim = R"({
  "format": 1,
  "map": "lab.map",
  "models": "models",
  "inventory": "/srv/lab/inventory.json",
  "backends": {"arm": "sim", "forcetorque": "sim", "gripper": "sim", "cameras": "sim", "lasers": "sim",
               "drive": "sim", "barcode": "sim", "labdevices": "sim"}
})";

std::string error(const std::string& text) {
  auto f = RobotFile::parse(text, "robot.json", "/etc/labseq");
  REQUIRE_FALSE(f.ok());
  return f.error().message;
}

std::string withBackend(const std::string& key, const std::string& value) {
  std::string text = kAllSim;
  const std::string from = "\"" + key + "\": \"sim\"";
  text.replace(text.find(from), from.size(), "\"" + key + "\": " + value);
  return text;
}

}  // namespace

TEST_CASE("a robot file names every backend; paths are relative to the file's folder") {
  auto f = RobotFile::parse(kAllSim, "robot.json", "/etc/labseq");
  REQUIRE_MESSAGE(f.ok(), (f.ok() ? "" : f.error().message));
  CHECK(f->mapFile == "/etc/labseq/lab.map");
  CHECK(f->modelDir == "/etc/labseq/models");
  CHECK(f->inventoryFile == "/srv/lab/inventory.json");
  for (std::size_t i = 0; i < kBackendCount; ++i) CHECK(f->backends[i].simulated());
}

TEST_CASE("a driver is named with its address") {
  auto f = RobotFile::parse(withBackend("forcetorque", R"({"driver": "ati-netft", "address": "192.168.1.20"})"), "robot.json", "/etc");
  REQUIRE(f.ok());
  CHECK(f->backend(Backend::ForceTorque).driver == "ati-netft");
  CHECK(f->backend(Backend::ForceTorque).address == "192.168.1.20");
  CHECK_FALSE(f->backend(Backend::ForceTorque).simulated());
  CHECK(f->backend(Backend::Gripper).simulated());
}

TEST_CASE("a bad robot file is refused with the file, the entry and why") {
  CHECK(error("{").find("robot file robot.json: not JSON") == 0);
  CHECK(error(R"({"format": 1, "backends": {}})").find("backends.arm: missing: name every backend") != std::string::npos);
  std::string missing = kAllSim;
  missing.replace(missing.find(", \"labdevices\": \"sim\""), std::string(", \"labdevices\": \"sim\"").size(), "");
  CHECK(error(missing).find("robot file robot.json: backends.labdevices: missing") == 0);
  CHECK(error(withBackend("lasers", R"({"driver": "hokuyo", "address": "10.0.0.2"})"))
            .find("backends.lasers.driver: unknown driver 'hokuyo' (known: sim, sick-lms)") != std::string::npos);
  CHECK(error(withBackend("arm", R"({"driver": "pa10-arcnet", "address": "arc0"})")).find("(known: sim)") != std::string::npos);
  CHECK(error(withBackend("gripper", R"({"driver": "modbus-tcp"})")).find("backends.gripper.address: missing: driver 'modbus-tcp' needs") !=
        std::string::npos);
  CHECK(error(withBackend("drive", R"("socketcan")")).find("backends.drive: \"socketcan\" needs an address") != std::string::npos);
  CHECK(error(withBackend("cameras", R"({"driver": "v4l2", "adress": "/dev/video0"})")).find("unknown key 'adress'") != std::string::npos);
  std::string extra = kAllSim;
  extra.insert(extra.find("\"backends\""), "\"speed\": 2, ");
  CHECK(error(extra).find("top level: unknown key 'speed'") != std::string::npos);
  std::string unknown = kAllSim;
  unknown.insert(unknown.find("\"arm\""), "\"vacuum\": \"sim\", ");
  CHECK(error(unknown).find("backends: unknown backend 'vacuum'") != std::string::npos);
  CHECK(error(R"({"format": 3, "backends": {}})").find("format: must be 1") != std::string::npos);
}

TEST_CASE("a missing robot file says so") {
  auto f = RobotFile::load("/nonexistent/robot.json");
  REQUIRE_FALSE(f.ok());
  CHECK(f.error().message == "robot file /nonexistent/robot.json: cannot read the file");
}
