// Formatter throughput (`labseq fmt`) on the 200,000-line benchmark database of bench_lint (100
// files of 20 functions of 100 lines, the same statement mix, generated the same way):
//   1. lang::formatSource over every file in memory, one core: lines/s and MB/s (median of 10 runs
//      after a first, reported apart). The generated text is not in the canonical layout
//      (`[CTRL, fz=-5N]`), so every file is rewritten.
//   2. The same on the formatted text (every file already canonical, the case of CI's check).
//   3. `labseq fmt --check` of the formatted database as a process (median of 5), reading included.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli/huge_heap.hpp"
#include "lang/format.hpp"

using namespace labseq;
using Clock = std::chrono::steady_clock;

namespace {

double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// bench_lint's declarations and statement mix (test/bench/bench_lint.cpp), Lua left out.
const char* kDecls = R"(# Declarations shared by every generated file.
attribute holding in {false, charger, sampler, pipette, scanner} = charger
attribute gripper in {empty, nunc, cedex} = empty
attribute tubeempty in {true, false} = true  reasonability
color blue angle 215deg
color red angle 20deg
trsf lidgrip = 0 0 120mm 0 180deg 0
trsf disp = 0 0 0 0 0 0
trsf approach = 0 0 -50mm 0 0 0
trsf camera = 0 0 300mm 180deg 0 0
trsf via = 10mm 20mm 0 0 0 0
trsf stop = 20mm 0 0 0 0 0
device centrifuge
  station 4.20m 1.35m 90deg
  base 600mm 0 400mm 0 0 90deg
  frame lid 0 0 100mm 0 0 0
  frame rotor 0 0 50mm 0 0 0
end
device rack
  station 1.20m 3.35m 0deg
  base 500mm 100mm 300mm 0 0 0
  frame slot1 10mm 0 0 0 0 0
  frame slot2 20mm 0 0 0 0 0
end
function Leaf0(at: device, depth: length)
  move at * approach
  fmove [ABORT, fz=15N] at * lidgrip
end
function Leaf1(at: device, depth: length)
  movej at * approach
end
function Leaf2(at: device, depth: length)
  mobile move at
end
)";

std::string statement(int fn, int i) {
  switch ((fn * 7 + i) % 16) {
    case 0: return "  move centrifuge * disp * lidgrip";
    case 1: return "  movej rack.slot1 * inv(lidgrip)";
    case 2: return "  fmove [CTRL, fz=-5N] [ABORT, fz=15N, f=30N] centrifuge.lid * lidgrip";
    case 3: return "  call Leaf" + std::to_string(i % 3) + " centrifuge 35mm";
    case 4: return "  pushspeed 0.5";
    case 5: return "  popspeed";
    case 6: return "  newtrsf t" + std::to_string(i) + " 0 0 " + std::to_string(i % 50) + "mm 0 0 0";
    case 7: return "  settrsf disp 0 0 5mm 0 0 10deg";
    case 8: return "  multtrsf disp approach";
    case 9: return "  open";
    case 10: return "  close   # grip the tube";
    case 11: return "  callif TRANS disp < 5mm Leaf1 rack 2mm";
    case 12: return "  mobile move centrifuge";
    case 13: return "  centermodel centrifuge disp camera * centrifuge";
    case 14: return "  circle approach via stop rack * lidgrip";
    default: return "  wait 2s";
  }
}

// The files' texts: decl.seq, then `files` files of `fnPerFile` functions of `linesPerFn` lines,
// pushspeed/popspeed kept balanced as bench_lint keeps them.
std::vector<std::string> generate(int files, int fnPerFile, int linesPerFn) {
  std::vector<std::string> out{kDecls};
  for (int f = 0; f < files; ++f) {
    std::ostringstream text;
    for (int k = 0; k < fnPerFile; ++k) {
      const int fn = f * fnPerFile + k, body = linesPerFn - 2;
      text << "function Action" << fn << "\n  checkstate REQUIRES holding=false, gripper=nunc CHANGES gripper=empty\n";
      int depth = 0;
      for (int i = 1; i < body; ++i) {
        std::string s = statement(fn, i);
        if (s == "  popspeed" && depth == 0) s = statement(fn, i + 5);
        if (s == "  pushspeed 0.5" && i >= body - 2) s = "  open";
        if (s == "  pushspeed 0.5") ++depth;
        if (s == "  popspeed") --depth;
        if (i == body - 1 && depth > 0) {
          depth = 0;
          s = "  popspeed";
        }
        text << s << '\n';
      }
      text << "end\n";
    }
    out.push_back(text.str());
  }
  return out;
}

// Formats every text 11 times; prints the first run and the median of the other ten. Returns the
// formatted texts, or nothing if one failed.
std::vector<std::string> formatAll(const char* what, const std::vector<std::string>& texts, std::size_t lines, std::size_t bytes) {
  std::vector<std::string> result(texts.size());
  std::vector<double> cpu;
  double first = 0;
  for (int rep = 0; rep < 11; ++rep) {
    const double c0 = cpuMs();
    for (std::size_t i = 0; i < texts.size(); ++i) {
      Result<std::string> r = lang::formatSource(texts[i]);
      if (!r) {
        std::cerr << "file " << i << ": " << r.error().message << '\n';
        return {};
      }
      result[i] = std::move(*r);
    }
    const double c = cpuMs() - c0;
    if (rep == 0) first = c;
    else cpu.push_back(c);
  }
  const double m = median(cpu);
  std::printf("  %s: cpu median %.1f ms: %.2f M lines/s, %.1f MB/s  (first run %.1f ms)\n", what, m, lines / m / 1e3, bytes / m / 1e3,
              first);
  return result;
}

// Wall time of `labseq fmt --check DIR` (-1 unless it exits 0, i.e. finds every file formatted);
// `cpu` gets the child's user+system CPU time (the machine may be shared).
double runCheck(const std::string& dir, double& cpu) {
  std::fflush(stdout);  // or the child would print it again
  const auto t0 = Clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    ::execl(LABSEQ_BINARY, LABSEQ_BINARY, "fmt", "--check", dir.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  struct rusage ru {};
  ::wait4(pid, &status, 0, &ru);
  cpu = (ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e3 + (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e3;
  const double wall = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? wall : -1;
}

}  // namespace

int main() {
  // The heap the labseq program runs with (cli/huge_heap.hpp); LABSEQ_DEFAULT_HEAP=1 measures glibc's default.
  const bool hugeHeap = !std::getenv("LABSEQ_DEFAULT_HEAP") && cli::useHugePageHeap();
  const std::vector<std::string> texts = generate(100, 20, 100);
  std::size_t lines = 0, bytes = 0;
  for (const auto& t : texts) {
    lines += static_cast<std::size_t>(std::count(t.begin(), t.end(), '\n'));
    bytes += t.size();
  }
  std::printf("labseq fmt on the benchmark database: %zu files, %zu lines, %.1f MB (heap: %s)\n", texts.size(), lines, bytes / 1e6,
              hugeHeap ? "the labseq program's huge-page heap" : "glibc's default");
  const std::vector<std::string> formatted = formatAll("1. formatSource, every file rewritten", texts, lines, bytes);
  if (formatted.empty()) return 1;
  std::size_t formattedBytes = 0;
  for (const auto& t : formatted) formattedBytes += t.size();
  if (formatAll("2. formatSource, every file already formatted", formatted, lines, formattedBytes).empty()) return 1;

  char tmpl[] = "/tmp/labseq_bench_fmt_XXXXXX";
  const std::string dir = ::mkdtemp(tmpl);
  for (std::size_t i = 0; i < formatted.size(); ++i) std::ofstream(dir + "/file" + std::to_string(i) + ".seq") << formatted[i];
  std::vector<double> wall, cpu;
  for (int rep = 0; rep < 5; ++rep) {
    double c = 0;
    const double t = runCheck(dir, c);
    if (t < 0) {
      std::cerr << "labseq fmt --check did not find the formatted database formatted\n";
      return 1;
    }
    wall.push_back(t);
    cpu.push_back(c);
  }
  const double m = median(wall), mc = median(cpu);
  std::printf("  3. labseq fmt --check (a process, start and reading included): wall median %.1f ms (%.2f M lines/s, %.1f MB/s); "
              "cpu median %.1f ms (%.2f M lines/s)\n",
              m, lines / m / 1e3, formattedBytes / m / 1e3, mc, lines / mc / 1e3);
  std::filesystem::remove_all(dir);
  return 0;
}
