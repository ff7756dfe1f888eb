// Formatter throughput (`labseq fmt`) on the 200,000-line benchmark database of bench_lint (100
// files of 20 functions of 100 lines, test/bench/generated_database.hpp):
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
#include "test/bench/generated_database.hpp"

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
  const std::vector<std::string> texts = bench::generateTexts(100, 20, 100);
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
