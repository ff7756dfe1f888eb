#pragma once
// From the command line's --robot FILE and --inventory FILE to the simulated lab's options
// (docs/robot.md). The simulated lab is the robot this labseq builds, so every backend of the
// robot file must be `sim`: a driver is refused with the backend, the driver and its address.
#include <string>

#include "devices/common/result.hpp"
#include "devices/lab/sim_robot.hpp"
#include "devices/robot/robot_file.hpp"

namespace labseq::lab {

// The robot file's map, models and inventory over `options`; refused if a backend is a driver.
Result<> applyRobotFile(const robot::RobotFile& file, LabOptions& options);
// Reads FILE and applies it (labseq serve|repl|dryrun --robot FILE).
Result<> applyRobotFile(const std::string& path, LabOptions& options);
// Reads an inventory file into the options (labseq dryrun --inventory FILE).
Result<> applyInventory(const std::string& path, LabOptions& options);

}  // namespace labseq::lab
