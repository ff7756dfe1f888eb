#pragma once
// From the command line's --robot FILE and --inventory FILE to the simulated lab's options
// (docs/robot.md): the map, the models, the inventory and, per backend, the simulated twin or a
// driver (started when the robot binds; lab::LabOptions::backends).
// A server restarted on its journal starts from the journal's last inventory record instead.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "devices/common/result.hpp"
#include "devices/lab/inventory.hpp"
#include "devices/lab/sim_robot.hpp"
#include "devices/robot/robot_file.hpp"
#include "runtime/state/schema.hpp"

namespace labseq::lab {

// The robot file's map, models, inventory and backends over `options`.
Result<> applyRobotFile(const robot::RobotFile& file, LabOptions& options);
// Reads FILE and applies it (labseq serve|repl|dryrun --robot FILE).
Result<> applyRobotFile(const std::string& path, LabOptions& options);
// Reads an inventory file into the options (labseq serve|repl|dryrun --inventory FILE).
Result<> applyInventory(const std::string& path, LabOptions& options);

// The robot's inventory as its journal last recorded it: the last sample record `inventory`
// ({"inventory": <an inventory file>, "gripper": <the tube held, or null>}, Runtime::journalInventory).
struct JournalInventory {
  int64_t seq = 0;                    // the record's seq
  int64_t timeNs = 0;                 // and time (ns since the Unix epoch)
  Inventory inventory;                // its "inventory", checked as a file is (origin "journal J record seq N")
  std::optional<InventoryTube> held;  // its "gripper"
  std::string describe() const;       // "the journal (record seq 42, 2026-12-17T19:10:15.123Z)"
};

// Reads the journal at `journal` read-only (it takes no lock and writes nothing) and returns its
// last inventory record, or nullopt if it holds none. An error names the journal, the record's seq
// and why when that record is not a valid inventory; Journal::open's errors otherwise.
Result<std::optional<JournalInventory>> lastJournalInventory(const std::filesystem::path& journal, const state::Schema& schema);
// Where a local lab (serve, the REPL's local mode) takes its inventory from, in this order:
// --inventory FILE (the technician says what the lab holds now), the last inventory record of an
// existing journal (a restart: the tubes stand where the robot last journaled them), the robot
// file's `inventory`, the built-in inventory. Applies it to `options` (after applyRobotFile) and
// returns which one, for the operator: "FILE", "the journal (record seq N, TIME)", "the robot
// file's inventory FILE", "the built-in inventory".
struct InventorySources {
  std::string inventoryFile;        // --inventory FILE; empty: none
  std::filesystem::path journal;    // the journal the host opens
  bool freshJournal = false;        // the host creates it (nothing to restart from)
  std::vector<std::string> roots;   // the script database (the journal's schema; scripts that do not check are the host's to refuse)
};
Result<std::string> chooseInventory(const InventorySources& sources, LabOptions& options);

}  // namespace labseq::lab
