#pragma once
// A dry run: the one host (labseq::Runtime, the same policy as the server and the REPL) over the
// simulated lab, on simulated time as fast as the CPU allows, with a timeline of what ran when.
// Its state journal is a fresh one in a temporary folder: a dry run never touches the lab's.
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "devices/lab/sim_robot.hpp"
#include "runtime/labseq.hpp"

namespace labseq::lab {

struct TimelineEntry {
  std::string function;  // the function whose code ran the command
  std::string file;
  uint32_t line = 0;
  std::string command;   // builtin name
  uint16_t depth = 0;
  double start = 0, end = 0;  // simulated s
  bool failed = false;
};

struct ActionEntry {  // one call of a high-level function (depth 2 below the invoked sequence)
  std::string name;
  double start = 0, end = 0;
  bool ok = false;
};

struct RunResult {
  bool ok = false;
  std::optional<Refusal> refused;  // refused before anything ran (nothing moved, state unchanged)
  Outcome outcome;                 // how it ended, when it ran
  std::string error;               // the refusal's or the VM's message
  std::string where;               // "Function (file:line)" of the failing command
  double simSeconds = 0;
  double wallSeconds = 0;
  std::vector<TimelineEntry> timeline;
  std::vector<ActionEntry> actions;
};

class World {
 public:
  explicit World(LabOptions options = {}, std::vector<std::string> roots = {"scripts", "stdlib"});
  ~World();

  // Reads and checks the scripts, sets up the simulated lab, opens the host over a fresh journal.
  // False with the diagnostics or the reason.
  bool load(std::string& why);
  // The starting state, "ATTR=VALUE" each (journaled as the dry run's operator settings).
  Result<> setState(const std::vector<std::string>& assignments);
  // Invokes a function (as the process-control system would) and runs it to its end on simulated
  // time. progress (optional) is called after every poll with the current simulated time.
  RunResult run(const std::string& function, const std::vector<std::string>& args = {},
                const std::function<void(const RunResult&, double simNow)>& progress = {});

  SimRobot& robot() { return *robot_; }
  const vm::Program& program() const { return *runtime_->program(); }
  Runtime& runtime() { return *runtime_; }
  Database& database() { return runtime_->database(); }
  std::string describeState() const { return runtime_->describeState(); }

 private:
  static void observe(void* self, const vm::Event& e);
  LabOptions options_;
  std::vector<std::string> roots_;
  std::unique_ptr<SimRobot> robot_;
  std::filesystem::path journalDir_;
  std::unique_ptr<Runtime> runtime_;
  RunResult* current_ = nullptr;
  std::vector<std::size_t> open_;  // timeline entries running, by depth
  std::vector<std::size_t> openActions_;
};

}  // namespace labseq::lab
