// SIGKILL a child that writes the journal at random moments; after each kill the journal must be
// sound, contiguous, contain every acknowledged commit, and recover to the independently replayed state.
#include <doctest/doctest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "lab_schema.hpp"
#include "test_util.hpp"

using namespace labseq::state;

namespace {

struct Trial {
  std::vector<Seq> acked;
  bool killed = false;  // false: the child exited on its own (an error)
};

// The delay counts from the fork (wait_acks = 0) or from the child's wait_acks-th acknowledgement
// (1 = journal opened and recovered), so kills also land deep in the sequence on a slow disk.
Trial run_child(const std::filesystem::path& journal, unsigned seed, std::chrono::microseconds delay,
                int wait_acks = 0) {
  int fds[2];
  REQUIRE(::pipe2(fds, O_CLOEXEC) == 0);
  const std::string seed_text = std::to_string(seed);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // fd 3 must survive exec: dup2 clears O_CLOEXEC, but not when the fds are equal.
    if (fds[1] == 3 ? ::fcntl(3, F_SETFD, 0) < 0 : ::dup2(fds[1], 3) < 0) ::_exit(5);
    ::execl(LABSEQ_CRASH_CHILD, LABSEQ_CRASH_CHILD, journal.c_str(), seed_text.c_str(), nullptr);
    ::_exit(6);
  }
  ::close(fds[1]);
  Trial t;
  Seq seq = 0;
  while (static_cast<int>(t.acked.size()) < wait_acks && ::read(fds[0], &seq, sizeof seq) == sizeof seq)
    t.acked.push_back(seq);
  std::this_thread::sleep_for(delay);
  ::kill(pid, SIGKILL);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  t.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  while (::read(fds[0], &seq, sizeof seq) == sizeof seq) t.acked.push_back(seq);
  ::close(fds[0]);
  return t;
}

}  // namespace

TEST_CASE("SIGKILL at random points never loses an acknowledged commit or tears a record") {
  testing::TempDir dir;
  const auto journal = dir / "crash.db";
  const Schema schema = testing::lab_schema();
  const auto initial = testing::initial_by_name(schema);
  {  // killing during creation is covered by its own test; here every child finds the journal
    auto sm = StateMachine::open(journal, schema);
    REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  }
  std::mt19937 rng(20261212);
  constexpr int kTrials = 250;
  int with_acks = 0, with_interrupted = 0, deep = 0;
  std::size_t acked_total = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int trial = 0; trial < kTrials; ++trial) {
    // thirds: timed from the fork, from the open, from a random 2nd..7th commit
    const int wait_acks = trial % 3 == 2 ? 2 + static_cast<int>(rng() % 6) : trial % 3;
    const auto delay = std::chrono::microseconds(rng() % (wait_acks > 1 ? 3'000 : 30'000));
    const Trial t = run_child(journal, static_cast<unsigned>(rng()), delay, wait_acks);
    INFO("trial " << trial << ", killed " << delay.count() << " us after ack " << wait_acks << " (0 = fork)");
    if (wait_acks > 1) ++deep;
    REQUIRE_MESSAGE(t.killed, "the child exited by itself (see its stderr)");
    acked_total += t.acked.size();
    if (t.acked.size() > 1) ++with_acks;  // the first ack is the open
    const auto raw = testing::read_raw(journal, initial);
    REQUIRE_MESSAGE(raw.error.empty(), raw.error);
    REQUIRE(raw.integrity == "ok");
    REQUIRE(raw.contiguous());
    REQUIRE(raw.old_value_mismatches == 0);
    REQUIRE(raw.snapshot == raw.replayed);  // the snapshot is updated in the same transaction
    for (Seq s : t.acked) REQUIRE(s <= raw.max_seq());
    if (!raw.open_changes.empty()) ++with_interrupted;

    auto sm = StateMachine::open(journal, schema);
    REQUIRE_MESSAGE(sm.ok(), sm.error().message);
    CHECK(sm->interrupted_at_open().size() == raw.open_changes.size());
    REQUIRE(testing::state_by_name(*sm) == testing::expected_after_recovery(raw));
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  MESSAGE(kTrials << " kills in " << secs << " s; " << with_acks << " child(ren) acknowledged commits, " << with_interrupted
                  << " left an invocation open, " << acked_total << " acknowledged commits checked");
  CHECK(with_acks >= deep);  // every deep trial had acknowledged commits to check
  CHECK(with_interrupted > 10);  // the kills really land mid-function
  const auto final_raw = testing::read_raw(journal, initial);
  CHECK(final_raw.open_changes.empty());
  CHECK(final_raw.kinds.at("override") > 0);
}

TEST_CASE("SIGKILL during creation leaves either no journal or a complete one") {
  testing::TempDir dir;
  const Schema schema = testing::lab_schema();
  std::mt19937 rng(7);
  int created = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const auto journal = dir / ("create-" + std::to_string(trial) + ".db");
    const Trial t = run_child(journal, 1, std::chrono::microseconds(rng() % 80'000));
    REQUIRE(t.killed);
    if (!std::filesystem::exists(journal)) {
      REQUIRE(t.acked.empty());
      continue;
    }
    ++created;
    const auto raw = testing::read_raw(journal, testing::initial_by_name(schema));
    REQUIRE(raw.integrity == "ok");
    REQUIRE(raw.contiguous());
    REQUIRE(raw.kinds.at("created") == 1);
    auto sm = StateMachine::open(journal, schema);
    REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  }
  MESSAGE(created << " of 30 children got as far as linking the journal into place");
}
