// VM dispatch cost: a function of 1,000 straight-line calls of a no-op builtin with the signature
// (Number, Length, Symbol), invoked 10,000 times from the host. Figure to meet: <= 10 ns per call.
#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <tuple>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "lang/diagnostics.hpp"
#include "runtime/database.hpp"
#include "runtime/vm/vm.hpp"

using namespace labseq;

namespace {

double sink = 0;
std::size_t symbolBytes = 0;

ActionStatus noop3(const vm::CallContext& c, vm::ActionSlot&) {
  // Reads its three operands, as a real builtin would.
  sink += c.number(0) + c.number(1);
  symbolBytes += c.text(2).size();
  return ActionStatus::Succeeded;
}

ActionStatus noop0(const vm::CallContext&, vm::ActionSlot&) { return ActionStatus::Succeeded; }

double cpuNs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e9 + ts.tv_nsec;
}

class NullHost : public vm::Host {
 public:
  Eigen::Isometry3d deviceFrame(uint32_t) override { return Eigen::Isometry3d::Identity(); }
};

}  // namespace

int main(int argc, char** argv) {
  const int kCalls = 1000;
  const int kInvocations = argc > 1 ? std::atoi(argv[1]) : 10000;

  vm::BuiltinTable table;
  {
    vm::Builtin b;
    b.signature = {"noop3", {{vm::ArgKind::Number, "scale", false, {}}, {vm::ArgKind::Length, "distance", false, {}},
                             {vm::ArgKind::Symbol, "label", false, {}}}, 0, "no-op"};
    b.start = noop3;
    table.add(b);
    vm::Builtin z;
    z.signature = {"noop", {}, 0, "no-op without operands"};
    z.start = noop0;
    table.add(z);
  }
  char tmpl[] = "/tmp/labseq_bench_vm_XXXXXX";
  std::string dir = ::mkdtemp(tmpl);
  {
    std::ofstream out(dir + "/bench.seq");
    out << "function Bench\n";
    for (int i = 0; i < kCalls; ++i) out << "  noop3 0.5 " << (i % 100) << "mm sample" << (i % 7) << "\n";
    out << "end\nfunction Bench0\n";
    for (int i = 0; i < kCalls; ++i) out << "  noop\n";
    out << "end\n";
  }
  Database db({dir}, table);
  if (!db.refresh()) {
    lang::printDiagnostics(std::cerr, db.sources(), db.diagnostics(), lang::DiagnosticFormat::Text);
    return 1;
  }
  auto program = db.program();
  std::filesystem::remove_all(dir);

  NullHost host;
  vm::Vm machine(table, host, nullptr);
  vm::ErrorText why;
  if (!machine.load(program, why)) {
    std::cerr << why.view() << "\n";
    return 1;
  }
  auto measure = [&](const char* name) {
    uint32_t fn = static_cast<uint32_t>(program->findFunction(name));
    std::vector<double> perCall, cpuPerCall;
    for (int rep = 0; rep < 5; ++rep) {
      auto t0 = std::chrono::steady_clock::now();
      double c0 = cpuNs();
      for (int i = 0; i < kInvocations; ++i) {
        machine.invoke(fn, {});
        if (machine.run() != vm::RunState::Finished) {
          std::cerr << "unexpected state " << vm::runStateName(machine.state()) << ": " << machine.error() << "\n";
          std::exit(1);
        }
      }
      auto t1 = std::chrono::steady_clock::now();
      cpuPerCall.push_back((cpuNs() - c0) / (double(kInvocations) * kCalls));
      perCall.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / (double(kInvocations) * kCalls));
    }
    std::sort(perCall.begin(), perCall.end());
    std::sort(cpuPerCall.begin(), cpuPerCall.end());
    return std::make_tuple(perCall.front(), perCall[perCall.size() / 2], cpuPerCall[cpuPerCall.size() / 2]);
  };
  auto [best, median, cpu] = measure("Bench");
  auto [best0, median0, cpu0] = measure("Bench0");
  std::printf("bench_vm: %d invocations x %d builtin calls (Number, Length, Symbol), 5 repetitions\n", kInvocations, kCalls);
  // The verdict uses this thread's CPU time: on a shared machine wall time also counts the time the
  // thread waited for a core.
  std::printf("  ns per call (noop3 with 3 operands): wall best %.2f  median %.2f; cpu median %.2f  (figure: <= 10 ns, cpu) %s\n",
              best, median, cpu, cpu <= 10.0 ? "MET" : "MISSED");
  std::printf("  ns per call (noop without operands): wall best %.2f  median %.2f; cpu median %.2f\n", best0, median0, cpu0);
  std::printf("  (checksum %.1f %zu)\n", sink, symbolBytes);
  return 0;
}
