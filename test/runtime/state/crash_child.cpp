// Crash-test child: runs Table II style invocations against a journal until it is killed.
// After every commit that returned, it writes the journal's last seq (int64) to fd 3: the parent
// checks that every such acknowledged record survived the SIGKILL.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <random>
#include <string_view>

#include "test/runtime/state/lab_schema.hpp"
#include "runtime/state/state_machine.hpp"

using namespace labseq::state;
using labseq::Error;
using labseq::ErrorCode;

namespace {

struct Function {
  const char* name;
  const char* required;
  const char* changes;
};

constexpr Function kCycle[] = {
    {"UnparkCharger", "holding=charger", "holding=false"},
    {"PickTubeStorage", "holding=false gripper=empty", "gripper=nunc"},
    {"HoldTubeSampler", "holding=false gripper=nunc tubeempty=true", "holding=sampler"},
    {"TakeTubeSampler", "holding=sampler", "holding=false tubeempty=false"},
    {"LoadAndRunCentrifuge", "holding=false gripper=nunc centrifugeloaded=false", "gripper=empty centrifugeloaded=true"},
    {"OpenFridge", "holding=false gripper=empty fridge=closed", "fridge=open"},
    {"StopAndUnloadCentrifuge", "holding=false gripper=empty centrifugeloaded=true", "gripper=nunc centrifugeloaded=false"},
    {"PlaceTubeWaste", "holding=false gripper=nunc", "gripper=empty tubeempty=true"},
    {"CloseFridge", "holding=false gripper=empty fridge=open", "fridge=closed"},
    {"ParkCharger", "holding=false gripper=empty", "holding=charger"},
};

void ack(const StateMachine& sm) {
  const Seq seq = sm.journal().lastSeq();
  if (::write(3, &seq, sizeof seq) != sizeof seq) std::_Exit(4);
}

[[noreturn]] void die(const Error& e) {
  std::fprintf(stderr, "crash child: %s\n", e.message.c_str());
  std::_Exit(2);
}

template <class R>
void must(const R& r) {
  if (!r.ok()) die(r.error());
}

}  // namespace

// Usage: crash_child JOURNAL SEED open|create
int main(int argc, char** argv) {
  if (argc != 4) return 2;
  std::mt19937 rng(static_cast<unsigned>(std::strtoul(argv[2], nullptr, 10)));
  auto opened = std::string_view(argv[3]) == "create" ? StateMachine::create(argv[1], testing::labSchema())
                                                      : StateMachine::open(argv[1], testing::labSchema());
  if (!opened) die(opened.error());
  StateMachine& sm = *opened;
  ack(sm);
  for (unsigned i = 0;; ++i) {
    const Function& f = kCycle[i % std::size(kCycle)];
    const auto required = sm.schema().parseConditions(f.required).value();
    const auto changes = sm.schema().parseConditions(f.changes).value();
    if (auto refusal = sm.check(required)) {
      auto r = sm.begin(f.name, "", required, changes);
      if (r.ok() || r.error().code != ErrorCode::Refused) die(Error{ErrorCode::Invalid, "expected a refusal"});
      ack(sm);
      for (const auto& failure : refusal->failures) {
        must(sm.overrideValue(failure.attr, failure.required, "crash test: restore", "crash-child"));
        ack(sm);
      }
    }
    auto id = sm.begin(f.name, "i=" + std::to_string(i), required, changes);
    must(id);
    ack(sm);
    const unsigned roll = rng() % 100;
    if (roll < 80)
      must(sm.complete(*id));
    else if (roll < 90)
      must(sm.fail(*id, "crash test: simulated failure"));
    else
      must(sm.abort(*id, "crash test: simulated abort"));
    ack(sm);
    if (roll % 7 == 0) {
      must(sm.recordSample("barcode", "{\"i\": " + std::to_string(i) + "}"));
      ack(sm);
    }
  }
}
