#include "devices/lab/robot_setup.hpp"

namespace labseq::lab {

Result<> applyRobotFile(const robot::RobotFile& file, LabOptions& options) {
  for (std::size_t i = 0; i < robot::kBackendCount; ++i) {
    const auto b = static_cast<robot::Backend>(i);
    const robot::BackendChoice& c = file.backend(b);
    if (!c.simulated())
      return Error{ErrorCode::Refused, "robot file " + file.origin + ": backend '" + robot::backendName(b) + "': driver '" + c.driver + "' at " +
                                           c.address + " is not in this labseq yet; only 'sim' runs here (docs/robot.md)"};
  }
  if (!file.mapFile.empty()) options.mapFile = file.mapFile;
  if (!file.modelDir.empty()) options.modelDir = file.modelDir;
  if (!file.inventoryFile.empty()) return applyInventory(file.inventoryFile, options);
  return {};
}

Result<> applyRobotFile(const std::string& path, LabOptions& options) {
  auto file = robot::RobotFile::load(path);
  if (!file) return file.error();
  return applyRobotFile(*file, options);
}

Result<> applyInventory(const std::string& path, LabOptions& options) {
  auto inv = Inventory::load(path);
  if (!inv) return inv.error();
  options.inventory = std::move(*inv);
  return {};
}

}  // namespace labseq::lab
