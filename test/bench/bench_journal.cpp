// Latency of a journaled state change (SQLite WAL, synchronous=FULL: one fsync per commit) on the
// disk of the given directory. Usage: bench_journal [DIR] [N]; DIR defaults to the build tree.
#include <sys/vfs.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "test/runtime/state/lab_schema.hpp"
#include "runtime/state/state_machine.hpp"

using namespace labseq::state;
using labseq::Error;
using Clock = std::chrono::steady_clock;

namespace {

void report(const char* what, std::vector<double> us) {
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) { return us[static_cast<std::size_t>(q * static_cast<double>(us.size() - 1))]; };
  std::printf("%-44s n=%zu  median %8.1f us  p99 %8.1f us  max %8.1f us\n", what, us.size(), at(0.5), at(0.99),
              us.back());
}

template <class F>
std::vector<double> timeEach(int n, F&& f) {
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto t = Clock::now();
    f(i);
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t).count());
  }
  return us;
}

[[noreturn]] void die(const Error& e) {
  std::fprintf(stderr, "bench_journal: %s\n", e.message.c_str());
  std::exit(1);
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path base = argc > 1 ? argv[1] : LABSEQ_BENCH_TMP;
  const int n = argc > 2 ? std::atoi(argv[2]) : 2000;
  std::filesystem::create_directories(base);
  const auto path = base / "bench_journal.db";
  for (const char* suffix : {"", "-wal", "-shm", ".watermark"}) std::filesystem::remove(path.string() + suffix);
  struct statfs fs {};
  statfs(base.c_str(), &fs);
  std::printf("journal %s (filesystem magic 0x%lx%s)\n", path.c_str(), static_cast<unsigned long>(fs.f_type),
              fs.f_type == 0x01021994 ? ", tmpfs: NOT a disk figure" : "");

  {
    auto opened = StateMachine::create(path, testing::labSchema());
    if (!opened) die(opened.error());
    StateMachine& sm = *opened;
    const AttrIndex fridge = sm.schema().findAttribute("fridge").value();
    auto toggleOverride = [&](int i) {
      if (auto r = sm.overrideValue(fridge, static_cast<Value>(i % 2), "bench", "bench"); !r) die(r.error());
    };
    report("override, fresh journal (1 commit)", timeEach(n, toggleOverride));

    if (auto r = sm.overrideValue(fridge, 0, "bench: start closed", "bench"); !r) die(r.error());
    const auto open = sm.schema().parseConditions("fridge=open").value();
    const auto closed = sm.schema().parseConditions("fridge=closed").value();
    report("begin + complete (2 commits, 1 change)", timeEach(n / 2, [&](int i) {
             const auto& req = i % 2 ? open : closed;
             const auto& chg = i % 2 ? closed : open;
             auto id = sm.begin("Toggle", "", req, chg);
             if (!id) die(id.error());
             if (auto r = sm.complete(*id); !r) die(r.error());
           }));

    report("sample record (1 commit)", timeEach(n, [&](int i) {
             if (auto r = sm.recordSample("barcode", "{\"n\": " + std::to_string(i) + "}"); !r) die(r.error());
           }));
    // By now SQLite has auto-checkpointed (every 1000 WAL pages) and rewrites the -wal from its start.
    report("override, after auto-checkpoints (1 commit)", timeEach(n, toggleOverride));
  }
  const auto t = Clock::now();
  auto reopened = StateMachine::open(path, testing::labSchema());
  if (!reopened) die(reopened.error());
  std::printf("reopen (integrity_check + recovery) of %lld records: %.1f ms\n",
              static_cast<long long>(reopened->journal().lastSeq()),
              std::chrono::duration<double, std::milli>(Clock::now() - t).count());
}
