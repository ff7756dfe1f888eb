// Lint-and-compile throughput of the script database, with `luac5.4 -p` on the equivalent Lua as
// an anchor, and the cost of re-checking one edited file before an invocation.
//   1. 200,000 lines in 2,000 functions (100 files), Database refresh from scratch on one core:
//      figure to meet >= 2.4 million lines/s (median of 10 runs after a first, reported apart).
//   2. `labseq lint` of it as a process, and the same program written in Lua parsed by
//      `luac5.4 -p` (skipped with a note if absent), both timed as processes.
//   3. A database of 500 files: one body edit, then refresh(): figure < 2 ms; with the directory
//      watch, and with the stat-every-file fallback.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>  // part 3 alone under callgrind: --collect-atstart=no
#else
#define CALLGRIND_TOGGLE_COLLECT
#endif

#include "builtins/standard.hpp"
#include "cli/huge_heap.hpp"
#include "lang/statecheck.hpp"
#include "runtime/database.hpp"
#include "test/bench/generated_database.hpp"

using namespace labseq;
using Clock = std::chrono::steady_clock;

namespace {

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

// CPU time of this thread: the machine may be shared, so both wall and CPU time are printed.
double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

// Writes decl.seq and `files` files actions<N>.seq of the benchmark database (generated_database.hpp);
// returns the total line count. Optionally the equivalent Lua into `lua`.
std::size_t generate(const std::string& dir, int files, int fnPerFile, int linesPerFn, std::string* lua) {
  std::filesystem::create_directories(dir);
  const std::vector<std::string> texts = bench::generateTexts(files, fnPerFile, linesPerFn, lua);
  for (std::size_t i = 0; i < texts.size(); ++i)
    std::ofstream(dir + (i == 0 ? std::string("/decl.seq") : "/actions" + std::to_string(i - 1) + ".seq")) << texts[i];
  return static_cast<std::size_t>(bench::kDeclLines) + static_cast<std::size_t>(files) * static_cast<std::size_t>(fnPerFile) * static_cast<std::size_t>(linesPerFn);
}

std::size_t countLines(const std::string& dir) {
  std::size_t n = 0;
  for (auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path());
    n += static_cast<std::size_t>(std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n'));
  }
  return n;
}

bool hasProgram(const char* name) {
  std::string cmd = std::string("command -v ") + name + " >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Wall time of running a program to its end (-1 if it fails); `cpu` gets the child's user+system
// CPU time, so the process's start-up and page faults are counted.
double runProcess(const std::vector<std::string>& argv, double& cpu) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  auto t0 = Clock::now();
  pid_t pid = ::fork();
  if (pid == 0) {
    int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  int status = 0;
  struct rusage ru {};
  ::wait4(pid, &status, 0, &ru);
  auto t1 = Clock::now();
  cpu = (ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e3 + (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e3;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
  return ms(t1 - t0);
}

// Runs a program 5 times; prints its median wall and CPU time as lines a second. False if it failed.
bool timeProcess(const char* what, const std::vector<std::string>& argv, std::size_t lines) {
  std::vector<double> wall, cpu;
  for (int rep = 0; rep < 5; ++rep) {
    double c = 0;
    double t = runProcess(argv, c);
    if (t < 0) return false;
    wall.push_back(t);
    cpu.push_back(c);
  }
  double best = *std::min_element(wall.begin(), wall.end()), m = median(wall), mc = median(cpu);
  std::printf("  %s: wall best %.1f ms (%.2f M lines/s)  median %.1f ms (%.2f M lines/s); cpu median %.1f ms (%.2f M lines/s)\n", what, best,
              lines / best / 1e3, m, lines / m / 1e3, mc, lines / mc / 1e3);
  return true;
}

// Refreshes after a body edit of one file, 40 times; prints the medians. False if an edit was missed.
bool editRecheck(const vm::BuiltinTable& table, const std::string& dir, int files, std::size_t lines, ChangeDetection detection,
                 bool profile) {
  Database db({dir}, table, detection);
  if (!db.refresh()) {
    std::cerr << "500-file database is not clean\n";
    return false;
  }
  std::string edited = dir + "/actions" + std::to_string(files / 2) + ".seq";
  std::string original;
  {
    std::ifstream in(edited);
    original.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::vector<double> edits, editsCpu, noEdit;
  std::size_t compiled = 0, statted = 0, idleStatted = 0;
  bool full = false;
  for (int rep = 0; rep < 40; ++rep) {
    // A body-only edit: the size changes too, so the edit is seen whatever the clock granularity.
    std::string text = original;
    std::size_t at = text.find("  open\n");
    if (rep % 2 == 0 && at != std::string::npos) text.replace(at, 7, "  close\n");
    {
      std::ofstream out(edited, std::ios::trunc);
      out << text;
    }
    auto t0 = Clock::now();
    double c0 = cpuMs();
    if (profile) CALLGRIND_TOGGLE_COLLECT;
    bool ok = db.refresh();
    if (profile) CALLGRIND_TOGGLE_COLLECT;
    editsCpu.push_back(cpuMs() - c0);
    auto t1 = Clock::now();
    if (!ok || db.stats().filesReparsed != 1) {
      std::cerr << "edit not seen or not clean (reparsed " << db.stats().filesReparsed << ")\n";
      return false;
    }
    compiled = db.stats().functionsCompiled;
    statted = db.stats().filesStatted;
    full = full || db.stats().fullRecheck;
    edits.push_back(ms(t1 - t0));
    auto t2 = Clock::now();
    db.refresh();
    auto t3 = Clock::now();
    idleStatted = db.stats().filesStatted;
    noEdit.push_back(ms(t3 - t2));
  }
  const char* how = detection == ChangeDetection::Watch ? "with the directory watch" : "stat-ing every file (ChangeDetection::StatEveryFile)";
  std::printf("  re-check after a body edit of one file in a database of %d files (%zu lines), %s: wall median %.3f ms  best %.3f ms; "
              "cpu median %.3f ms (%zu files stat-ed, %zu functions recompiled, full recheck: %s)  (figure: < 2 ms) %s\n",
              files, lines, how, median(edits), *std::min_element(edits.begin(), edits.end()), median(editsCpu), statted, compiled,
              full ? "yes" : "no", median(editsCpu) < 2.0 ? "MET" : "MISSED");
  std::printf("    refresh with nothing changed: wall median %.3f ms (%zu files stat-ed)\n", median(noEdit), idleStatted);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  // bench_lint [FILES]: FILES files of 20 functions of 100 lines for part 1 (default 100); a smaller
  // value gives a quick run for a profiler (valgrind --tool=callgrind build/.../bench_lint 10).
  const int files = argc > 1 ? std::max(1, std::atoi(argv[1])) : 100;
  const int fiveFiles = argc > 1 ? std::max(2, files * 5) : 500;
  // bench_lint FILES PART: only part 1 or only part 3 (the edit re-check), with callgrind's collection
  // switched on around the measured refresh() calls only, e.g.
  //   valgrind --tool=callgrind --collect-atstart=no bench_lint 100 3
  const int part = argc > 2 ? std::atoi(argv[2]) : 0;
  const bool onlyEdit = part == 3;
  // The heap the labseq program runs with (cli/huge_heap.hpp); LABSEQ_DEFAULT_HEAP=1 measures glibc's default.
  const bool hugeHeap = !std::getenv("LABSEQ_DEFAULT_HEAP") && cli::useHugePageHeap();
  vm::BuiltinTable table;
  builtins::registerStandard(table, nullptr);
  char tmpl[] = "/tmp/labseq_bench_lint_XXXXXX";
  std::string root = ::mkdtemp(tmpl);

  if (!onlyEdit) {
  // 1. 200,000 lines in 2,000 functions.
  std::string big = root + "/big";
  std::string lua;
  std::size_t lines = generate(big, files, 20, 100, &lua);
  std::size_t counted = countLines(big);
  // The first refresh in this process also pays the kernel for the pages malloc maps for the
  // trees (page faults; glibc keeps them for later runs): it is reported on its own, and the
  // figure is the median of the runs after it.
  constexpr int kRuns = 10;
  std::vector<double> times, cpu;
  double coldWall = 0, coldCpu = 0;
  for (int rep = 0; rep <= kRuns; ++rep) {
    auto t0 = Clock::now();
    double c0 = cpuMs();
    Database db({big}, table);
    if (part == 1) CALLGRIND_TOGGLE_COLLECT;
    bool ok = db.refresh();
    if (part == 1) CALLGRIND_TOGGLE_COLLECT;
    auto t1 = Clock::now();
    double c = cpuMs() - c0;
    if (!ok || db.declarations().functions().size() != static_cast<std::size_t>(files) * 20 + 3) {
      std::cerr << "generated database is not clean: " << db.diagnostics().errorCount() << " errors\n";
      lang::printDiagnostics(std::cerr, db.sources(), db.diagnostics(), lang::DiagnosticFormat::Text);
      return 1;
    }
    if (rep == 0) {
      coldWall = ms(t1 - t0), coldCpu = c;
      continue;
    }
    cpu.push_back(c);
    times.push_back(ms(t1 - t0));
  }
  double best = *std::min_element(times.begin(), times.end()), med = median(times);
  double cpuMed = median(cpu);
  std::printf("bench_lint: %zu lines (%zu counted), %d functions in %d files; Database refresh from scratch, one core; heap: %s\n",
              lines, counted, files * 20 + 3, files + 1,
              hugeHeap ? "huge pages, as the labseq program runs (LABSEQ_DEFAULT_HEAP=1 for glibc's default)" : "glibc's default");
  std::printf("  first run in this process: wall %.1f ms, cpu %.1f ms (%.2f M lines/s)\n", coldWall, coldCpu, counted / coldCpu / 1e3);
  std::printf("  lint+compile, %d runs after it: wall best %.1f ms (%.2f M lines/s)  median %.1f ms (%.2f M lines/s); cpu median %.1f ms (%.2f M lines/s)"
              "  (figure: >= 2.4 M lines/s) %s\n",
              kRuns, best, counted / best / 1e3, med, counted / med / 1e3, cpuMed, counted / cpuMed / 1e3,
              counted / cpuMed / 1e3 >= 2.4 ? "MET" : "MISSED");

  // 1b. The same with the state-machine checker after compiling, as `labseq lint` runs it.
  {
    std::vector<double> withChecker;
    for (int rep = 0; rep < kRuns; ++rep) {
      double c0 = cpuMs();
      Database db({big}, table);
      db.setAnalysis(lang::checkStateMachine);
      if (!db.refresh()) {
        std::cerr << "generated database is not clean under the state-machine checker\n";
        lang::printDiagnostics(std::cerr, db.sources(), db.diagnostics(), lang::DiagnosticFormat::Text);
        return 1;
      }
      withChecker.push_back(cpuMs() - c0);
    }
    double m = median(withChecker);
    std::printf("  with the state-machine checker too (labseq lint): cpu median %.1f ms (%.2f M lines/s)\n", m, counted / m / 1e3);
  }

  // 2. The Lua anchor.
  std::string luaFile = root + "/big.lua";
  {
    std::ofstream out(luaFile);
    out << lua;
  }
  // `labseq lint` as a process, as a technician or an editor runs it: start-up, reading, the
  // first touch of every page of the trees (page faults) and the state-machine checker included.
  if (!timeProcess("labseq lint as a process (start-up and first-touch page faults included)", {LABSEQ_BINARY, "lint", big}, counted))
    std::printf("  labseq lint as a process: failed\n");
  if (hasProgram("luac5.4")) {
    std::size_t luaLines = static_cast<std::size_t>(std::count(lua.begin(), lua.end(), '\n'));
    std::string what = "anchor luac5.4 -p on the same program in Lua (" + std::to_string(luaLines) + " lines, " + std::to_string(lua.size()) +
                       " bytes, one file, process included)";
    if (!timeProcess(what.c_str(), {"luac5.4", "-p", luaFile}, luaLines))
      std::printf("  luac5.4 -p: the generated Lua did not parse (anchor skipped)\n");
  } else {
    std::printf("  anchor skipped: luac5.4 is not installed (apt-get install lua5.4)\n");
  }

  }  // !onlyEdit
  if (part == 1) {
    std::filesystem::remove_all(root);
    return 0;
  }

  // 3. One edited file in a database of 500 files, re-checked before an invocation: with the
  // directory watch (the default) and with a stat of every file (the fallback).
  std::string five = root + "/five";
  std::size_t fiveLines = generate(five, fiveFiles, 4, 100, nullptr);
  for (auto detection : {ChangeDetection::Watch, ChangeDetection::StatEveryFile})
    if (!editRecheck(table, five, fiveFiles, fiveLines, detection, part == 3)) return 1;
  std::filesystem::remove_all(root);
  return 0;
}
