// labseq dryrun [FUNCTION]: runs a function against the simulated lab on simulated time (docs/lab.md).
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "cli/lint_support.hpp"
#include "devices/lab/report.hpp"
#include "devices/lab/world.hpp"

namespace labseq::cli {

namespace {

std::string clock(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%2d:%05.2f", static_cast<int>(s / 60), s - 60 * static_cast<int>(s / 60));
  return b;
}

}  // namespace

void addDryrun(CLI::App& app, int& exitCode) {
  struct Options {
    std::string function = "SampleManagement";
    std::string report;
    std::string fault = "none";
    uint64_t seed = 1;
    uint64_t labSeed = 1;
    std::string map = "scripts/lab.map";
    std::string models = "scripts/models";
    std::vector<std::string> paths;
    bool commands = false;
    bool noProgress = false;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("dryrun", "Run a function against the simulated lab on simulated time (default: SampleManagement)");
  sub->add_option("function", opts->function, "The function to invoke (no parameters)");
  sub->add_option("--report", opts->report, "Write an HTML report with SVG pictures and vision snapshots into this directory");
  sub->add_option("--fault", opts->fault, "Inject a fault: none barcode obstacle moved model force lid can drop")
      ->check(CLI::IsMember({"none", "barcode", "obstacle", "moved", "model", "force", "lid", "can", "drop"}));
  sub->add_option("--seed", opts->seed, "Seed of the injected fault (which one, when, how much)");
  sub->add_option("--lab-seed", opts->labSeed, "Seed of the simulated sensors' noise");
  sub->add_option("--map", opts->map, "Lab map");
  sub->add_option("--models", opts->models, "Vision models directory");
  sub->add_option("--scripts", opts->paths, "Script roots (default: scripts stdlib)");
  sub->add_flag("--commands", opts->commands, "List every command with its script line, not only the actions");
  sub->add_flag("--no-progress", opts->noProgress, "No progress bar even on a terminal");
  sub->callback([opts, &exitCode] {
    lab::LabOptions lo;
    lo.mapFile = opts->map;
    lo.modelDir = opts->models;
    lo.seed = opts->labSeed;
    lab::parseFault(opts->fault, lo.fault);
    lo.faultSeed = opts->seed;
    lo.record = !opts->report.empty();
    if (!opts->report.empty()) {
      std::string why;
      if (!lab::prepareReportDir(opts->report, why)) {
        std::cerr << "labseq dryrun: " << why << "\n";
        exitCode = 2;
        return;
      }
      lo.snapshotDir = opts->report + "/snapshots";
    }
    lab::World world(lo, opts->paths.empty() ? defaultRoots() : opts->paths);
    installAnalyses(world.database());
    std::string why;
    if (!world.load(why)) {
      std::cerr << "labseq dryrun: " << why << "\n";
      exitCode = 2;
      return;
    }
    const bool tty = ::isatty(1) && !opts->noProgress;
    int total = 0;
    if (int f = world.program().findFunction(opts->function); f >= 0)
      for (const auto& in : world.program().functions[f]->code) total += in.op == vm::Op::CALL;
    auto progress = [&](const lab::RunResult& r, double now) {
      if (!tty || total == 0) return;
      static int last = -1;
      const int done = static_cast<int>(r.actions.size());
      const int tenth = static_cast<int>(now * 2);
      if (tenth == last) return;
      last = tenth;
      const int width = 30, filled = width * std::min(done, total) / total;
      std::printf("\r[%s%s] %2d/%d %-26s sim %s", std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), done, total,
                  r.actions.empty() ? "" : r.actions.back().name.c_str(), clock(now).c_str());
      std::fflush(stdout);
    };
    std::printf("dry run of %s on the simulated lab (fault: %s, seed %llu)\n", opts->function.c_str(), opts->fault.c_str(),
                static_cast<unsigned long long>(opts->seed));
    lab::RunResult r = world.run(opts->function, progress);
    if (tty) std::printf("\r%80s\r", "");
    std::printf("\ntimeline (simulated time)\n");
    if (opts->commands) {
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
      std::printf("  %s - %s  %s\n", clock(0).c_str(), clock(r.simSeconds).c_str(), opts->function.c_str());
    }
    const auto& robot = world.robot();
    if (!robot.events().empty()) {
      std::printf("\nevents\n");
      for (const auto& e : robot.events()) std::printf("  %s\n", e.c_str());
    }
    if (!robot.messages().empty()) {
      std::printf("\nmessages\n");
      for (const auto& m : robot.messages()) std::printf("  %s\n", m.c_str());
    }
    if (!r.ok) {
      std::printf("\nFAILED in %s: %s\n", r.where.c_str(), r.error.c_str());
      std::printf("safe stop: the running motion was halted, the arm brakes are on, the platform stands still;\n"
                  "the attributes the failed functions would have changed are UNKNOWN until an operator sets them.\n");
    }
    std::printf("\nfinal state: %s\n", world.gate().describe().c_str());
    std::printf("devices:\n%s", robot.deviceSummary().c_str());
    const auto& s = robot.sample();
    std::printf("sample record:\n");
    std::printf("  sample tube        %s%s\n", s.sampleTube.empty() ? "-" : s.sampleTube.c_str(), s.sampled ? " (filled at the sampler)" : "");
    std::printf("  centrifuged        %.0f s\n", s.spunSeconds);
    if (s.counted)
      std::printf("  CEDEX              tube %s: %.3g cells/ml, viability %.1f %%\n", s.cedexTube.c_str(), s.cellCount, s.viability);
    else
      std::printf("  CEDEX              %s\n", s.cedexTube.empty() ? "no measurement" : ("tube " + s.cedexTube + ": measurement not finished").c_str());
    std::printf("  supernatant tube   %s\n", s.barcodeRead ? s.supernatantTube.c_str() : "barcode not read");
    std::printf("  fridge position    %s\n", s.fridgePlace.empty() ? "-" : s.fridgePlace.c_str());
    std::printf("\nsimulated %s (%.1f s), wall %.3f s: %.0fx faster than real time; arm min joint margin %.1f deg\n", clock(r.simSeconds).c_str(),
                r.simSeconds, r.wallSeconds, r.wallSeconds > 0 ? r.simSeconds / r.wallSeconds : 0.0, robot.minJointMargin() * 57.29577951308232);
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
