#pragma once
// A robot and the runtime loop over it, as one object: what `labseq serve`
// and the REPL's local mode run. openLocalLab() is defined by the program that links a robot
// (cli/cmd_serve.cpp binds the simulated lab of devices/lab).
#include <memory>
#include <string>
#include <vector>

#include "runtime/control/engine.hpp"

namespace labseq::server {

struct LocalOptions {
  std::vector<std::string> roots;   // script database
  std::string journal;
  bool createJournal = false;       // a new journal (the REPL's simulated lab); else it must exist
  double tick = 0.01;               // s per loop tick; 0 = unpaced (as fast as possible)
  double speed = 1;                 // simulated seconds per wall second (the simulated lab)
  std::string scratchDir;           // REPL lines; empty = none
  uint64_t seed = 1;
  std::string fault;                // a fault to inject into the simulated lab (see labseq dryrun)
  uint64_t faultSeed = 1;
  int realtimePriority = 0;
  bool keepLastGood = false;
  std::string robotFile;            // --robot FILE (docs/robot.md); empty: the built-in simulated lab
  std::string inventoryFile;        // --inventory FILE: what the lab holds now; else an existing journal's last
                                    // inventory record, else the robot file's (docs/robot.md, "The inventory")
};

struct LocalLab {
  std::shared_ptr<void> robotOwner;  // the robot (and device-frame) object
  std::unique_ptr<control::Engine> engine;
  std::string description;           // "simulated lab (seed 1, 20x real time)"
  std::string inventorySource;       // where the inventory came from: "FILE", "the journal (record seq N, TIME)", ...
};

// Builds the robot, opens the engine (the host registers the commands) (not started). Null with why.
std::unique_ptr<LocalLab> openLocalLab(const LocalOptions& options, std::string& why);

}  // namespace labseq::server
