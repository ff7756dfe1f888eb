// bench_one_by_one: issue 13's figure. The paper's process-control system invokes one action at a
// time; with the one host that must end exactly as SampleManagement does. For fault `moved` seeds
// 1..N (default 100) and a few seeds of every other fault kind: SampleManagement as one invocation
// on a fresh simulated lab (the dry run), and its 25 steps invoked one by one over the server
// (in-process Engine + Server, unpaced, a protocol client waiting for each end and stopping at the
// first failure) on another fresh lab with the same seeds. Compared: success, or the failing step,
// device and message; and the final attribute state. Prints "N/N same" per fault kind and every
// difference.
// Usage: bench_one_by_one [N] [SEEDS_PER_OTHER_KIND]   (run from the source directory)
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "devices/lab/world.hpp"
#include "test/devices/lab/sim_rig.hpp"

using namespace labseq;
using namespace labseq::lab;
using labseq::test::json;

namespace {

struct Ending {
  bool ok = false;
  std::string step, device, message;
  std::map<std::string, std::string> state;
  bool operator==(const Ending&) const = default;
};

std::string show(const Ending& e) {
  std::string s = e.ok ? "ok" : "failed in " + e.step + " (" + e.device + "): " + e.message;
  s += " |";
  for (const auto& [k, v] : e.state) s += " " + k + "=" + v;
  return s;
}

Ending whole(const LabOptions& o) {
  Ending e;
  World w(o);
  std::string why;
  if (!w.load(why)) {
    e.message = "load: " + why;
    return e;
  }
  RunResult r = w.run("SampleManagement");
  e.ok = r.ok;
  if (!r.ok) {
    for (const auto& a : r.actions)
      if (!a.ok) e.step = a.name;
    e.device = r.outcome.device;
    e.message = r.error;
  }
  std::istringstream in(w.describeState());
  std::string kv;
  while (in >> kv) e.state[kv.substr(0, kv.find('='))] = kv.substr(kv.find('=') + 1);
  return e;
}

Ending oneByOne(const LabOptions& o, const std::vector<std::string>& steps, const std::string& name) {
  Ending e;
  test::SimRig rig(name, o);
  auto c = rig.client();
  e.ok = true;
  for (const auto& step : steps) {
    json end = test::runToEnd(*c, "invoke", {{"function", step}});
    if (end.contains("error") && !end.contains("status")) {  // refused at the invoke
      e = {false, step, "refused", end["error"].value("message", ""), {}};
      break;
    }
    if (end.value("status", "") != "finished") {
      e.ok = false;
      e.step = step;
      e.device = end["error"]["data"].value("device", "");
      e.message = end["error"].value("message", "");
      break;
    }
  }
  const json attributes = test::call(*c, "state")["result"]["attributes"];
  for (auto it = attributes.begin(); it != attributes.end(); ++it) e.state[it.key()] = it.value().get<std::string>();
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 100;
  const int others = argc > 2 ? std::atoi(argv[2]) : 3;
  const auto steps = test::sampleManagementSteps();
  if (steps.size() != 25) {
    std::fprintf(stderr, "bench_one_by_one: expected the 25 calls of scripts/SampleManagement.seq, found %zu (run from the source directory)\n", steps.size());
    return 2;
  }
  struct Kind {
    FaultKind kind;
    int seeds;
  };
  const Kind kinds[] = {{FaultKind::DeviceMoved, n},      {FaultKind::BarcodeUnreadable, others}, {FaultKind::Obstacle, others},
                        {FaultKind::ModelNotFound, others}, {FaultKind::ForceLimit, others},        {FaultKind::LidStuck, others},
                        {FaultKind::CanTimeout, others},   {FaultKind::TubeDropped, others}};
  int allSame = 0, all = 0;
  for (const Kind& k : kinds) {
    int same = 0, failedWhole = 0;
    std::vector<std::string> diffs;
    for (int seed = 1; seed <= k.seeds; ++seed) {
      LabOptions o;
      o.fault = k.kind;
      o.faultSeed = static_cast<uint64_t>(seed);
      const Ending a = whole(o);
      const Ending b = oneByOne(o, steps, std::string("one-by-one-") + faultName(k.kind));
      failedWhole += !a.ok;
      if (a == b) ++same;
      else diffs.push_back("  seed " + std::to_string(seed) + "\n    whole:      " + show(a) + "\n    one by one: " + show(b));
    }
    std::printf("%-10s %d/%d same (%d of them failed as SampleManagement)\n", faultName(k.kind), same, k.seeds, failedWhole);
    for (const auto& d : diffs) std::printf("%s\n", d.c_str());
    std::fflush(stdout);
    allSame += same;
    all += k.seeds;
  }
  std::printf("all        %d/%d same\n", allSame, all);
  return allSame == all ? 0 : 1;
}
