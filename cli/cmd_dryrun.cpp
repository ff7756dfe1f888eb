// labseq dryrun [FUNCTION [ARG...]]: runs a function through the one host against the simulated lab
// on simulated time (docs/lab.md).
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "cli/lint_support.hpp"
#include "devices/lab/report.hpp"
#include "devices/lab/robot_setup.hpp"
#include "devices/lab/world.hpp"

namespace labseq::cli {

namespace {

std::string clock(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%2d:%05.2f", static_cast<int>(s / 60), s - 60 * static_cast<int>(s / 60));
  return b;
}

std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
  return s;
}

void printTimeline(const lab::RunResult& r, const std::string& function, bool commands) {
  std::printf("\ntimeline (simulated time)\n");
  if (commands) {
    for (const auto& t : r.timeline)
      std::printf("  %s - %s  %*s%-14s %s:%u (%s)%s\n", clock(t.start).c_str(), clock(t.end).c_str(), 2 * (t.depth - 1), "", t.command.c_str(),
                  t.file.c_str(), t.line, t.function.c_str(), t.failed ? "  FAILED" : "");
  } else if (!r.actions.empty()) {
    for (std::size_t i = 0; i < r.actions.size(); ++i) {
      const auto& a = r.actions[i];
      std::printf("  %2zu  %s - %s  %6.1f s  %s%s\n", i + 1, clock(a.start).c_str(), clock(a.end).c_str(), a.end - a.start, a.name.c_str(),
                  a.ok ? "" : "  FAILED");
    }
  } else {
    std::printf("  %s - %s  %s%s\n", clock(0).c_str(), clock(r.simSeconds).c_str(), function.c_str(), r.ok ? "" : "  FAILED");
  }
}

void printFailure(const lab::RunResult& r) {
  const Outcome& o = r.outcome;
  std::printf("\nFAILED in %s: %s\n", r.where.c_str(), r.error.c_str());
  if (o.moved)
    std::printf("safe stop: the running motion was halted, the arm brakes are on, the platform stands still.\n");
  else
    std::printf("nothing had moved in this invocation.\n");
  if (!o.unknown.empty())
    std::printf("unknown until an operator or a sensor sets them: %s\n", joined(o.unknown).c_str());
  if (!o.reestablished.empty()) std::printf("re-established from the robot's sensors: %s\n", joined(o.reestablished).c_str());
}

void printLab(const lab::SimRobot& robot) {
  std::printf("devices:\n%s", robot.deviceSummary().c_str());
  const auto& s = robot.sample();
  std::printf("sample record:\n");
  std::printf("  sample tube        %s%s\n", s.sampleTube.empty() ? "-" : s.sampleTube.c_str(), s.sampled ? " (filled at the sampler)" : "");
  std::printf("  centrifuged        %.0f s\n", s.spunSeconds);
  if (s.counted)
    std::printf("  CEDEX              tube %s: %.3g cells/ml, viability %.1f %%\n", s.cedexTube.c_str(), s.cellCount, s.viability);
  else
    std::printf("  CEDEX              %s\n", s.cedexTube.empty() ? "no measurement" : ("tube " + s.cedexTube + ": measurement not finished").c_str());
  std::string supernatant = "-";
  for (const auto& scan : robot.scans())  // only a tube that holds supernatant is the supernatant tube
    if (scan.content == "supernatant") supernatant = scan.tube;
  std::printf("  supernatant tube   %s\n", supernatant.c_str());
  for (const auto& scan : robot.scans())
    std::printf("  scanned tube       %s at %s (%s)\n", scan.tube.c_str(), scan.device.c_str(), scan.content.empty() ? "empty" : scan.content.c_str());
  std::printf("  fridge position    %s\n", s.fridgePlace.empty() ? "-" : s.fridgePlace.c_str());
  std::printf("inventory:\n%s", robot.inventoryReport().c_str());
}

}  // namespace

void addDryrun(CLI::App& app, int& exitCode) {
  struct Options {
    std::vector<std::string> call{"SampleManagement"};  // the function, then its arguments
    std::vector<std::string> state;
    std::string report;
    std::string fault = "none";
    uint64_t faultSeed = 1;
    uint64_t seed = 1;
    std::string map = "scripts/lab.map";
    std::string models = "scripts/models";
    std::string robotFile, inventory;
    std::vector<std::string> roots;
    bool commands = false;
    bool noProgress = false;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("dryrun", "Run a function through the host against the simulated lab on simulated time (default: SampleManagement)");
  sub->add_option("function", opts->call, "The function to invoke, then its arguments (e.g. HoldTube pipette 35mm)");
  sub->add_option("--state", opts->state, "Start from this state: ATTRIBUTE=VALUE (repeatable; the rest is the declared initial state)")
      ->allow_extra_args(false);  // one per --state, so that FUNCTION ARGS may follow
  sub->add_option("--report", opts->report, "Write an HTML report with SVG pictures and vision snapshots into this directory");
  sub->add_option("--fault", opts->fault, "Inject a fault: none barcode obstacle moved model force lid can drop")
      ->check(CLI::IsMember({"none", "barcode", "obstacle", "moved", "model", "force", "lid", "can", "drop"}));
  sub->add_option("--fault-seed", opts->faultSeed, "Seed of the injected fault (which one, when, how much)");
  sub->add_option("--seed", opts->seed, "Seed of the simulated sensors' noise");
  sub->add_option("--map", opts->map, "Lab map");
  sub->add_option("--models", opts->models, "Vision models directory");
  sub->add_option("--robot", opts->robotFile, "The robot file (docs/robot.md): every backend sim; its map, models and inventory replace --map and --models");
  sub->add_option("--inventory", opts->inventory, "The lab's inventory file (docs/robot.md; default: the robot file's, else the built-in lab)");
  sub->add_option("--db", opts->roots, "Script database roots (default: scripts stdlib)")->allow_extra_args(false);
  sub->add_flag("--commands", opts->commands, "List every command with its script line, not only the actions");
  sub->add_flag("--no-progress", opts->noProgress, "No progress bar even on a terminal");
  sub->callback([opts, &exitCode] {
    const std::string function = opts->call.empty() ? std::string("SampleManagement") : opts->call.front();
    const std::vector<std::string> args(opts->call.size() > 1 ? opts->call.begin() + 1 : opts->call.end(), opts->call.end());
    lab::LabOptions lo;
    lo.mapFile = opts->map;
    lo.modelDir = opts->models;
    lo.seed = opts->seed;
    lab::parseFault(opts->fault, lo.fault);
    lo.faultSeed = opts->faultSeed;
    lo.record = !opts->report.empty();
    if (!opts->robotFile.empty())
      if (auto st = lab::applyRobotFile(opts->robotFile, lo); !st) {
        std::cerr << "labseq dryrun: " << st.error().message << "\n";
        exitCode = 2;
        return;
      }
    if (robot::anyDriver(lo.backends)) {  // simulated time runs as fast as the CPU: no real device keeps up
      std::cerr << "labseq dryrun: robot file " << opts->robotFile << " names drivers (" << robot::describeDrivers(lo.backends)
                << "): a dry run simulates every backend; run it with `labseq serve --robot` or `labseq repl --robot`\n";
      exitCode = 2;
      return;
    }
    if (!opts->inventory.empty())
      if (auto st = lab::applyInventory(opts->inventory, lo); !st) {
        std::cerr << "labseq dryrun: " << st.error().message << "\n";
        exitCode = 2;
        return;
      }
    if (!opts->report.empty()) {
      std::string why;
      if (!lab::prepareReportDir(opts->report, why)) {
        std::cerr << "labseq dryrun: " << why << "\n";
        exitCode = 2;
        return;
      }
      lo.snapshotDir = opts->report + "/snapshots";
    }
    lab::World world(lo, opts->roots.empty() ? defaultRoots() : opts->roots);
    std::string why;
    if (!world.load(why)) {
      std::cerr << "labseq dryrun: " << why << "\n";
      exitCode = 2;
      return;
    }
    if (auto r = world.setState(opts->state); !r) {
      std::cerr << "labseq dryrun: " << r.error().message << "\n";
      exitCode = 2;
      return;
    }
    const bool tty = ::isatty(1) && !opts->noProgress;
    int total = 0;
    if (int f = world.program().findFunction(function); f >= 0)
      for (const auto& in : world.program().functions[f]->code) total += in.op == vm::Op::CALL;
    int lastTick = -1;
    auto progress = [&](const lab::RunResult& r, double now) {
      if (!tty || total == 0) return;
      const int done = static_cast<int>(r.actions.size());
      const int tick = static_cast<int>(now * 2);
      if (tick == lastTick) return;
      lastTick = tick;
      const int width = 30, filled = width * std::min(done, total) / total;
      std::printf("\r[%s%s] %2d/%d %-26s sim %s", std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), done, total,
                  r.actions.empty() ? "" : r.actions.back().name.c_str(), clock(now).c_str());
      std::fflush(stdout);
    };
    const std::string label = function + (args.empty() ? "" : " " + joined(args));
    lab::RunResult r = world.run(function, args, progress);
    if (r.refused) {
      // Refused before anything ran: nothing moved, the state is as it was.
      std::cerr << "labseq dryrun: " << label << " refused: " << r.refused->message << "\n";
      exitCode = r.refused->reason == Refused::NoSuchFunction || r.refused->reason == Refused::BadArguments ? 2 : 1;
      return;
    }
    if (tty) std::printf("\r%80s\r", "");
    std::printf("dry run of %s on the simulated lab (fault: %s, fault seed %llu, seed %llu)\n", label.c_str(), opts->fault.c_str(),
                static_cast<unsigned long long>(opts->faultSeed), static_cast<unsigned long long>(opts->seed));
    printTimeline(r, function, opts->commands);
    const auto& robot = world.robot();
    if (!robot.events().empty()) {
      std::printf("\nevents\n");
      for (const auto& e : robot.events()) std::printf("  %s\n", e.c_str());
    }
    if (!robot.messages().empty()) {
      std::printf("\nmessages\n");
      for (const auto& m : robot.messages()) std::printf("  %s\n", m.c_str());
    }
    if (!r.ok) printFailure(r);
    std::printf("\nfinal state: %s\n", world.describeState().c_str());
    if (const auto m = world.runtime().measured(); !m.empty()) {
      std::string names;
      for (const auto& [name, pose] : m) names += (names.empty() ? "" : ", ") + name;
      std::printf("measured and still valid: %s\n", names.c_str());
    }
    printLab(robot);
    std::printf("\nsimulated %s (%.1f s), wall %.3f s", clock(r.simSeconds).c_str(), r.simSeconds, r.wallSeconds);
    if (r.wallSeconds > 0 && r.simSeconds > 0) std::printf(": %.0fx faster than real time", r.simSeconds / r.wallSeconds);
    if (!robot.armMotions().empty()) std::printf("; arm min joint margin %.1f deg", robot.minJointMargin() * 57.29577951308232);
    std::printf("\n");
    if (!opts->report.empty()) {
      std::string err;
      if (lab::writeReport(opts->report, world, r, err))
        std::printf("report: %s/index.html\n", opts->report.c_str());
      else
        std::cerr << "labseq dryrun: report: " << err << "\n";
    }
    exitCode = r.ok ? 0 : 1;
  });
}

}  // namespace labseq::cli
