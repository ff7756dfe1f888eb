// 1,000 SIGKILLs at random points of SampleManagement, against the journal alone. Usage:
//   bench_journal_crash [DIR] [KILLS]        (DIR defaults to the build tree's disk, KILLS to 1000)
// The harness is this program run as a child (`--child`): it replays SampleManagement's 25 calls
// with their REQUIRES/CHANGES from scripts/SampleManagement.seq (as the runtime journals them: the
// execution's own start/end around the calls, a barcode sample at the scanner) through
// StateMachine, over and over, and reports every acknowledged commit's seq on fd 3. The parent
// kills it at a random moment, then checks the journal with plain SQLite and reopens it: committed
// records lost, torn records (integrity, gaps, a change whose old value is not the replayed one,
// a snapshot that differs from the replay) and executions without an end after recovery must all
// be 0. A harness over the state machine rather than `labseq serve`: what is measured is the
// journal, and 1,000 server starts (script check, simulated lab, TLS setup) on two shared cores
// would spend the time outside it; test/runtime/server/test_process.cpp kills the real server.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <thread>

#include "runtime/state/state_machine.hpp"
#include "test/runtime/state/raw_journal.hpp"

using namespace labseq::state;
using labseq::Error;
using labseq::ErrorCode;

namespace {

struct Call {
  const char* name;
  const char* required;
  const char* changes;
};

// scripts/SampleManagement.seq, in order, with each function's checkstate line.
constexpr Call kSampleManagement[] = {
    {"UnparkCharger", "holding=charger", "holding=false"},
    {"PickCedexCedex", "holding=false gripper=empty", "gripper=cedex"},
    {"PlaceCedexWaste", "holding=false gripper=cedex", "gripper=empty"},
    {"PickTubeStorage", "holding=false gripper=empty", "gripper=nunc tubeempty=true barcode=false"},
    {"HoldTubeSampler", "holding=false gripper=nunc tubeempty=true", "holding=sampler"},
    {"TakeTubeSampler", "holding=sampler", "holding=false tubeempty=false"},
    {"HoldTubePipette", "holding=false gripper=nunc", "holding=pipette"},
    {"TakeTubePipette", "holding=pipette", "holding=false"},
    {"LoadAndRunCentrifuge", "holding=false gripper=nunc centrifugeloaded=false", "gripper=empty centrifugeloaded=true"},
    {"PickCedexStorage", "holding=false gripper=empty", "gripper=cedex tubeempty=true barcode=false"},
    {"HoldCedexPipette", "holding=false gripper=cedex", "holding=pipette"},
    {"TakeCedexPipette", "holding=pipette", "holding=false"},
    {"PlaceCedexCedex", "holding=false gripper=cedex", "gripper=empty"},
    {"OpenFridge", "holding=false gripper=empty fridge=closed", "fridge=open"},
    {"StopAndUnloadCentrifuge", "holding=false gripper=empty centrifugeloaded=true", "gripper=nunc centrifugeloaded=false"},
    {"HoldTubePipette", "holding=false gripper=nunc", "holding=pipette"},
    {"TakeTubePipette", "holding=pipette", "holding=false"},
    {"PlaceTubeWaste", "holding=false gripper=nunc", "gripper=empty"},
    {"PickTubeStorageBarcode", "holding=false gripper=empty", "gripper=nunc tubeempty=true barcode=true"},
    {"HoldTubePipette", "holding=false gripper=nunc", "holding=pipette"},
    {"TakeTubePipette", "holding=pipette", "holding=false"},
    {"HoldTubeScanner", "holding=false gripper=nunc barcode=true", "holding=scanner"},
    {"TakeTubeScanner", "holding=scanner", "holding=false"},
    {"PlaceTubeAndCloseFridge", "holding=false gripper=nunc fridge=open", "gripper=empty fridge=closed"},
    {"ParkCharger", "holding=false", "holding=charger"},
};

Schema labSchema() {
  return Schema::create({
                            {"holding", {"false", "charger", "sampler", "pipette", "scanner"}, "charger", false},
                            {"gripper", {"empty", "nunc", "cedex"}, "empty", false},
                            {"tubeempty", {"true", "false"}, "true", true},
                            {"barcode", {"false", "true"}, "false", false},
                            {"centrifugeloaded", {"false", "true"}, "false", true},
                            {"fridge", {"closed", "open"}, "closed", false},
                        })
      .value();
}

testing::RawState initialByName(const Schema& schema) {
  testing::RawState out;
  for (const auto& a : schema.attributes()) out[a.name] = a.domain[a.initial];
  return out;
}

[[noreturn]] void die(const char* who, const Error& e) {
  std::fprintf(stderr, "bench_journal_crash %s: %s\n", who, e.message.c_str());
  std::_Exit(2);
}

template <class R>
void must(const R& r) {
  if (!r.ok()) die("child", r.error());
}

void ack(const StateMachine& sm) {
  const Seq seq = sm.journal().lastSeq();
  if (::write(3, &seq, sizeof seq) != sizeof seq) std::_Exit(4);
}

// The harness: SampleManagement until killed. After an interruption or a failure the operator puts
// the lab back in its initial state (overrides, journaled), as one would before the next run.
[[noreturn]] void child(const char* journal, unsigned seed) {
  std::mt19937 rng(seed);
  auto opened = StateMachine::open(journal, labSchema());
  if (!opened) die("child", opened.error());
  StateMachine& sm = *opened;
  ack(sm);
  const Schema& s = sm.schema();
  bool clean = false;  // the last run succeeded: the lab is where SampleManagement starts
  for (unsigned run = 0;; ++run) {
    for (AttrIndex a = 0; a < s.size() && !clean; ++a)
      if (sm.value(a) != s.attribute(a).initial) {
        must(sm.overrideValue(a, s.attribute(a).initial, "bench: operator resets the lab", "bench"));
        ack(sm);
      }
    auto exec = sm.begin("SampleManagement", "run=" + std::to_string(run), {}, {});
    must(exec);
    ack(sm);
    bool failed = false;
    for (const Call& c : kSampleManagement) {
      auto id = sm.begin(c.name, "", s.parseConditions(c.required).value(), s.parseConditions(c.changes).value());
      must(id);
      ack(sm);
      failed = rng() % 100 == 0;  // a rare failed step ends the execution
      must(failed ? sm.fail(*id, "bench: simulated failure") : sm.complete(*id));
      ack(sm);
      if (failed) break;
      if (std::strcmp(c.name, "TakeTubeScanner") == 0) {
        must(sm.recordSample("barcode", "{\"run\": " + std::to_string(run) + "}"));
        ack(sm);
      }
    }
    must(failed ? sm.fail(*exec, "a call failed") : sm.complete(*exec));
    ack(sm);
    clean = !failed;
  }
}

struct Totals {
  int kills = 0, selfExits = 0, lost = 0, torn = 0, refused = 0, unaccounted = 0;
  long long acked = 0;
  std::map<std::string, int> outcomes;  // of SampleManagement executions, after recovery
  int interruptedAtOpen = 0;
};

// One child, killed at a random moment; the checks of one kill.
void trial(const std::filesystem::path& journal, std::mt19937& rng, const char* self, Totals& t) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) std::exit(3);
  const std::string seed = std::to_string(rng());
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (fds[1] == 3 ? ::fcntl(3, F_SETFD, 0) < 0 : ::dup2(fds[1], 3) < 0) ::_exit(5);
    ::execl(self, self, "--child", journal.c_str(), seed.c_str(), nullptr);
    ::_exit(6);
  }
  ::close(fds[1]);
  // Kill after a random number of acknowledged commits (0 = during the open and recovery), plus a
  // random delay, so kills land before, inside and after commits and between the calls.
  const int waitAcks = static_cast<int>(rng() % 80);
  std::vector<Seq> acked;
  Seq seq = 0;
  while (static_cast<int>(acked.size()) < waitAcks && ::read(fds[0], &seq, sizeof seq) == sizeof seq) acked.push_back(seq);
  std::this_thread::sleep_for(std::chrono::microseconds(rng() % 4000));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)) {
    ++t.selfExits;  // 2: the harness hit an error (printed), 5/6: it could not start
    std::fprintf(stderr, "kill %d: the child exited by itself (status %d)\n", t.kills + 1,
                 WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  }
  ++t.kills;
  while (::read(fds[0], &seq, sizeof seq) == sizeof seq) acked.push_back(seq);
  ::close(fds[0]);
  t.acked += static_cast<long long>(acked.size());

  const Schema schema = labSchema();
  const auto raw = testing::readRaw(journal, initialByName(schema));
  for (Seq s : acked) t.lost += s > raw.maxSeq();
  if (!raw.error.empty() || raw.integrity != "ok" || !raw.contiguous() || raw.oldValueMismatches != 0 ||
      raw.snapshot != raw.replayed)
    ++t.torn;
  auto sm = StateMachine::open(journal, schema);
  if (!sm) {
    std::fprintf(stderr, "refused after kill %d: %s\n", t.kills, sm.error().message.c_str());
    ++t.refused;
    return;
  }
  t.interruptedAtOpen += static_cast<int>(sm->interruptedAtOpen().size());
  t.unaccounted += static_cast<int>(sm->journal().openInvocations().value().size());
}

// Every SampleManagement start and the outcome of its end record.
void countExecutions(const std::filesystem::path& journal, Totals& t) {
  auto j = Journal::open(journal, labSchema(), Access::ReadOnly);
  if (!j) die("parent", j.error());
  HistoryFilter all;
  all.limit = -1;
  std::map<Seq, std::string> outcome;
  for (const Record& r : j->history(all).value()) {
    if (r.kind == RecordKind::Start && r.function == "SampleManagement") outcome[r.seq] = "";
    if (r.kind == RecordKind::End && outcome.count(r.invocation)) outcome[r.invocation] = std::string(to_string(*r.outcome));
  }
  for (const auto& [seq, o] : outcome) {
    ++t.outcomes[o.empty() ? "no end record" : o];
    t.unaccounted += o.empty();
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::strcmp(argv[1], "--child") == 0) child(argv[2], static_cast<unsigned>(std::strtoul(argv[3], nullptr, 10)));
  const std::filesystem::path base = argc > 1 ? argv[1] : LABSEQ_BENCH_TMP;
  const int kills = argc > 2 ? std::atoi(argv[2]) : 1000;
  constexpr int kPerJournal = 100;  // a fresh journal every 100 kills keeps each check's replay short
  std::filesystem::create_directories(base);
  std::mt19937 rng(20261217);
  Totals t;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < kills; k += kPerJournal) {
    const auto journal = base / ("bench_journal_crash-" + std::to_string(k / kPerJournal) + ".db");
    for (const char* suffix : {"", "-wal", "-shm", ".watermark"}) std::filesystem::remove(journal.string() + suffix);
    { auto sm = StateMachine::create(journal, labSchema()); if (!sm) die("parent", sm.error()); }
    for (int i = k; i < std::min(kills, k + kPerJournal); ++i) trial(journal, rng, argv[0], t);
    countExecutions(journal, t);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int executions = 0;
  for (const auto& [o, n] : t.outcomes) executions += n;
  std::printf("%d SIGKILLs at random points of SampleManagement in %.0f s (%d journals of %d kills, %d child exits)\n",
              t.kills, secs, (kills + kPerJournal - 1) / kPerJournal, kPerJournal, t.selfExits);
  std::printf("acknowledged commits checked: %lld\n", t.acked);
  std::printf("committed records lost: %d\ntorn (integrity, gaps, old values, snapshot): %d\nrefused reopens: %d\n", t.lost,
              t.torn, t.refused);
  std::printf("SampleManagement executions: %d:", executions);
  for (const auto& [o, n] : t.outcomes) std::printf(" %s %d", o.c_str(), n);
  std::printf("\nexecutions or calls without an end record after recovery: %d (interrupted closed at reopen: %d)\n",
              t.unaccounted, t.interruptedAtOpen);
  return t.lost || t.torn || t.refused || t.unaccounted || t.selfExits ? 1 : 0;
}
