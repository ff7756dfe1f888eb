#pragma once
// The robot configuration file (docs/robot.md, "The robot file"): for each backend the robot is
// composed of, `sim` (the simulated lab) or a driver with its address; the lab map, the vision
// models and the inventory the robot starts from. `labseq serve|repl|dryrun --robot FILE`.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "devices/common/result.hpp"

namespace labseq::robot {

// The backends of the one Robot (docs/robot.md has what each interface is).
enum class Backend : uint8_t { Arm, ForceTorque, Gripper, Cameras, Lasers, Drive, Barcode, LabDevices };
inline constexpr std::size_t kBackendCount = 8;
const char* backendName(Backend b);  // its key in the file: "arm", "forcetorque", ...

struct BackendChoice {
  std::string driver = "sim";  // "sim" or one of the backend's drivers (knownDrivers)
  std::string address;         // the driver's: "192.168.1.20", "192.168.1.30:2111", "/dev/ttyUSB0", "can0"
  bool simulated() const { return driver == "sim"; }
};

// The drivers a robot file may name for a backend, besides "sim" (docs/robot.md lists them).
std::string knownDrivers(Backend b);  // "ati-netft" or "" for none

struct RobotFile {
  std::string origin;                  // the file, for messages
  std::string mapFile, modelDir;       // empty: the built-in lab's (scripts/lab.map, scripts/models)
  std::string inventoryFile;           // empty: the built-in inventory
  std::array<BackendChoice, kBackendCount> backends;
  const BackendChoice& backend(Backend b) const { return backends[static_cast<std::size_t>(b)]; }

  // Paths in the file are relative to `base` (the file's folder). Every error names the origin,
  // the entry and why; every backend must be named (no backend is simulated by omission).
  static Result<RobotFile> parse(std::string_view text, const std::string& origin, const std::filesystem::path& base);
  static Result<RobotFile> load(const std::string& path);
};

}  // namespace labseq::robot
