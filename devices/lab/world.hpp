#pragma once
// A dry run: the script database, the VM and the simulated lab, run on simulated time as fast as
// the CPU allows, with a timeline of what ran when.
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "devices/lab/sim_robot.hpp"
#include "runtime/vm/builtin.hpp"
#include "runtime/database.hpp"
#include "runtime/vm/vm.hpp"

namespace labseq::lab {

// The live attribute state in memory (a dry run does not touch the lab's journal).
class MemoryGate final : public vm::StateGate {
 public:
  void reset(const vm::Program& program);
  bool require(uint32_t function, const vm::Rule& rule, vm::ErrorText& why) override;
  void complete(uint32_t function, const vm::Rule& rule) override;
  void interrupted(uint32_t function, const vm::Rule& rule, std::string_view why) override;
  std::string describe() const;  // "holding=charger gripper=empty ..."
  int value(uint16_t attribute) const { return values_[attribute]; }  // -1: unknown

 private:
  const vm::Program* program_ = nullptr;
  std::vector<int> values_;
};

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
  std::string error;     // the VM's message
  std::string where;     // "Function (file:line)" of the failing command
  double simSeconds = 0;
  double wallSeconds = 0;
  std::vector<TimelineEntry> timeline;
  std::vector<ActionEntry> actions;
};

class World {
 public:
  explicit World(LabOptions options = {}, std::vector<std::string> roots = {"scripts", "stdlib"});
  ~World();

  Database& database() { return *db_; }  // install analyses before load()
  // Reads the scripts, sets up the simulated lab. False with the diagnostics or the reason.
  bool load(std::string& why);
  // Invokes a function without arguments and runs it to its end on simulated time.
  // progress (optional) is called after every poll with the VM's current action and time.
  RunResult run(const std::string& function, const std::function<void(const RunResult&, double simNow)>& progress = {});

  SimRobot& robot() { return *robot_; }
  const vm::Program& program() const { return *program_; }
  MemoryGate& gate() { return gate_; }
  vm::BuiltinTable& builtins() { return table_; }

 private:
  static void observe(void* self, const vm::Event& e);
  LabOptions options_;
  std::unique_ptr<SimRobot> robot_;
  vm::BuiltinTable table_;
  std::unique_ptr<Database> db_;
  std::shared_ptr<const vm::Program> program_;
  MemoryGate gate_;
  std::unique_ptr<vm::Vm> vm_;
  RunResult* current_ = nullptr;
  std::vector<std::size_t> open_;  // timeline entries running, by depth
  std::vector<std::size_t> openActions_;
};

}  // namespace labseq::lab
