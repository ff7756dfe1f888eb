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

#include "test/runtime/state/lab_schema.hpp"
#include "test/runtime/state/test_util.hpp"

using namespace labseq::state;
using labseq::ErrorCode;

namespace {

struct Trial {
  std::vector<Seq> acked;
  bool killed = false;  // false: the child exited on its own (an error)
};

// The delay counts from the fork (wait_acks = 0) or from the child's wait_acks-th acknowledgement
// (1 = journal opened and recovered), so kills also land deep in the sequence on a slow disk.
// `mode` "create" makes the child create the journal instead of opening it.
Trial runChild(const std::filesystem::path& journal, unsigned seed, std::chrono::microseconds delay,
                int waitAcks = 0, const char* mode = "open") {
  int fds[2];
  REQUIRE(::pipe2(fds, O_CLOEXEC) == 0);
  const std::string seedText = std::to_string(seed);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // fd 3 must survive exec: dup2 clears O_CLOEXEC, but not when the fds are equal.
    if (fds[1] == 3 ? ::fcntl(3, F_SETFD, 0) < 0 : ::dup2(fds[1], 3) < 0) ::_exit(5);
    ::execl(LABSEQ_CRASH_CHILD, LABSEQ_CRASH_CHILD, journal.c_str(), seedText.c_str(), mode, nullptr);
    ::_exit(6);
  }
  ::close(fds[1]);
  Trial t;
  Seq seq = 0;
  while (static_cast<int>(t.acked.size()) < waitAcks && ::read(fds[0], &seq, sizeof seq) == sizeof seq)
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
  const Schema schema = testing::labSchema();
  const auto initial = testing::initialByName(schema);
  {  // killing during creation is covered by its own test; here every child finds the journal
    auto sm = StateMachine::create(journal, schema);
    REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  }
  std::mt19937 rng(20261212);
  constexpr int kTrials = 250;
  int withAcks = 0, withInterrupted = 0, deep = 0;
  std::size_t ackedTotal = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int trial = 0; trial < kTrials; ++trial) {
    // thirds: timed from the fork, from the open, from a random 2nd..7th commit
    const int waitAcks = trial % 3 == 2 ? 2 + static_cast<int>(rng() % 6) : trial % 3;
    const auto delay = std::chrono::microseconds(rng() % (waitAcks > 1 ? 3'000 : 30'000));
    const Trial t = runChild(journal, static_cast<unsigned>(rng()), delay, waitAcks);
    INFO("trial " << trial << ", killed " << delay.count() << " us after ack " << waitAcks << " (0 = fork)");
    if (waitAcks > 1) ++deep;
    REQUIRE_MESSAGE(t.killed, "the child exited by itself (see its stderr)");
    ackedTotal += t.acked.size();
    if (t.acked.size() > 1) ++withAcks;  // the first ack is the open
    const auto raw = testing::readRaw(journal, initial);
    REQUIRE_MESSAGE(raw.error.empty(), raw.error);
    REQUIRE(raw.integrity == "ok");
    REQUIRE(raw.contiguous());
    REQUIRE(raw.oldValueMismatches == 0);
    REQUIRE(raw.snapshot == raw.replayed);  // the snapshot is updated in the same transaction
    for (Seq s : t.acked) REQUIRE(s <= raw.maxSeq());
    if (!raw.openChanges.empty()) ++withInterrupted;

    auto sm = StateMachine::open(journal, schema);
    REQUIRE_MESSAGE(sm.ok(), sm.error().message);
    CHECK(sm->interruptedAtOpen().size() == raw.openChanges.size());
    REQUIRE(testing::stateByName(*sm) == testing::expectedAfterRecovery(raw));
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  MESSAGE(kTrials << " kills in " << secs << " s; " << withAcks << " child(ren) acknowledged commits, " << withInterrupted
                  << " left an invocation open, " << ackedTotal << " acknowledged commits checked");
  CHECK(withAcks >= deep);  // every deep trial had acknowledged commits to check
  CHECK(withInterrupted > 10);  // the kills really land mid-function
  const auto finalRaw = testing::readRaw(journal, initial);
  CHECK(finalRaw.openChanges.empty());
  CHECK(finalRaw.kinds.at("override") > 0);
}

TEST_CASE("SIGKILL during creation leaves either no journal or a complete one") {
  testing::TempDir dir;
  const Schema schema = testing::labSchema();
  std::mt19937 rng(7);
  int created = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const auto journal = dir / ("create-" + std::to_string(trial) + ".db");
    const Trial t = runChild(journal, 1, std::chrono::microseconds(rng() % 80'000), 0, "create");
    REQUIRE(t.killed);
    if (!std::filesystem::exists(journal)) {
      REQUIRE(t.acked.empty());
      continue;
    }
    ++created;
    const auto raw = testing::readRaw(journal, testing::initialByName(schema));
    REQUIRE(raw.integrity == "ok");
    REQUIRE(raw.contiguous());
    REQUIRE(raw.kinds.at("created") == 1);
    auto sm = StateMachine::open(journal, schema);
    REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  }
  MESSAGE(created << " of 30 children got as far as linking the journal into place");
}

namespace {

enum class Damage { None, DeleteWal, TruncateWal, CorruptWal, DeleteShm, CorruptShm, TruncateMain, CorruptMain,
                    DeleteMain, DeleteWatermark, OlderCopy };

void damage(const std::filesystem::path& p, Damage d, const std::string& older, std::mt19937& rng) {
  const std::string wal = p.string() + "-wal", shm = p.string() + "-shm";
  auto corrupt = [&](const std::string& f, std::size_t from) {
    std::string bytes = testing::readBytes(f);
    REQUIRE(bytes.size() > from + 64);
    for (std::size_t i = from; i < bytes.size(); i += 97) bytes[i] = static_cast<char>(rng());
    testing::writeBytes(f, bytes);
  };
  switch (d) {
    case Damage::None: break;
    case Damage::DeleteWal: std::filesystem::remove(wal); break;
    case Damage::TruncateWal: std::filesystem::resize_file(wal, std::filesystem::file_size(wal) / 2); break;
    case Damage::CorruptWal: corrupt(wal, std::filesystem::file_size(wal) / 2); break;
    case Damage::DeleteShm: std::filesystem::remove(shm); break;
    case Damage::CorruptShm: corrupt(shm, 0); break;
    case Damage::TruncateMain: std::filesystem::resize_file(p, std::filesystem::file_size(p) / 2); break;
    case Damage::CorruptMain: corrupt(p, 4096); break;
    case Damage::DeleteMain: std::filesystem::remove(p); break;
    case Damage::DeleteWatermark: std::filesystem::remove(p.string() + ".watermark"); break;
    case Damage::OlderCopy:
      std::filesystem::remove(wal);
      std::filesystem::remove(shm);
      testing::writeBytes(p, older);
      break;
  }
}

}  // namespace

TEST_CASE("damage to the WAL, the -shm, the main file or the watermark after a SIGKILL is detected, never silent") {
  testing::TempDir dir;
  const Schema schema = testing::labSchema();
  const auto src = dir / "src.db";
  std::string older;
  {
    auto sm = StateMachine::create(src, schema);
    REQUIRE_MESSAGE(sm.ok(), sm.error().message);
    for (int i = 0; i < 300; ++i) REQUIRE(sm->recordSample("pad", "{\"pad\": \"" + std::string(300, 'p') + "\"}").ok());
  }  // closed: checkpointed into the main file, which now has pages to damage
  older = testing::readBytes(src);
  const Trial t = runChild(src, 99, std::chrono::microseconds(0), 40);  // killed right after its 40th commit
  REQUIRE(t.killed);
  REQUIRE(t.acked.size() >= 40);
  const Seq acked = t.acked.back();
  REQUIRE(std::filesystem::file_size(src.string() + "-wal") > 0);
  std::mt19937 rng(5);
  const std::pair<Damage, const char*> cases[] = {
      {Damage::None, "none"},           {Damage::DeleteWal, "-wal deleted"},   {Damage::TruncateWal, "-wal truncated"},
      {Damage::CorruptWal, "-wal corrupted"}, {Damage::DeleteShm, "-shm deleted"}, {Damage::CorruptShm, "-shm corrupted"},
      {Damage::TruncateMain, "main file truncated"}, {Damage::CorruptMain, "main file corrupted"},
      {Damage::DeleteMain, "main file deleted"}, {Damage::DeleteWatermark, "watermark deleted"},
      {Damage::OlderCopy, "replaced by an older copy"}};
  for (const auto& [d, name] : cases) {
    INFO(name);
    const auto p = dir / (std::string("case-") + std::to_string(static_cast<int>(d)) + ".db");
    for (const char* suffix : {"", "-wal", "-shm", ".watermark"})
      std::filesystem::copy_file(src.string() + suffix, p.string() + suffix);
    damage(p, d, older, rng);
    const std::string before = testing::readBytes(p);
    auto sm = StateMachine::open(p, schema);
    if (sm.ok()) {
      // Opened: then nothing acknowledged may be missing.
      CHECK(sm->journal().lastSeq() >= acked);
      CHECK(sm->journal().loss().empty());
      const bool harmless = d == Damage::None || d == Damage::DeleteShm || d == Damage::CorruptShm;
      CHECK_MESSAGE(harmless, "opened after damage that loses records");
      continue;
    }
    const std::string& why = sm.error().message;
    if (d == Damage::DeleteMain) {
      CHECK(sm.error().code == ErrorCode::NotFound);
      continue;
    }
    CHECK(sm.error().code == ErrorCode::Corrupt);
    if (std::filesystem::exists(p)) CHECK(testing::readBytes(p) == before);  // refused without writing
    if (d == Damage::DeleteWal || d == Damage::TruncateWal || d == Damage::CorruptWal || d == Damage::OlderCopy) {
      CHECK_MESSAGE(why.find("committed records were lost: records ") != std::string::npos, why);
      // Up to the watermark's seq: at least the last acknowledged one (the child may be killed
      // between a commit's watermark and its acknowledgement, so the watermark can be one ahead).
      const std::size_t dots = why.find("..", why.find("committed records were lost: records "));
      REQUIRE_MESSAGE(dots != std::string::npos, why);
      CHECK_MESSAGE(std::stoll(why.substr(dots + 2)) >= acked, why);
      CHECK_MESSAGE(why.find(" are missing", dots) != std::string::npos, why);
      auto reader = Journal::open(p, schema, Access::ReadOnly);  // a reader shows the loss and what is left
      REQUIRE_MESSAGE(reader.ok(), reader.error().message);
      CHECK(reader->loss().find("are missing") != std::string::npos);
    }
    if (d == Damage::DeleteWatermark) CHECK_MESSAGE(why.find("is missing, so whether committed records") != std::string::npos, why);
  }
}

TEST_CASE("after a detected loss the operator's accept-loss is journaled and every attribute becomes unknown") {
  testing::TempDir dir;
  const Schema schema = testing::labSchema();
  const auto p = dir / "j.db";
  { REQUIRE(StateMachine::create(p, schema).ok()); }
  const Trial t = runChild(p, 3, std::chrono::microseconds(0), 12);
  REQUIRE(t.killed);
  std::filesystem::remove(p.string() + "-wal");
  REQUIRE(StateMachine::open(p, schema).error().code == ErrorCode::Corrupt);
  CHECK(StateMachine::acceptLoss(p, schema, "", "op").error().code == ErrorCode::Invalid);  // a reason is required
  {
    auto sm = StateMachine::acceptLoss(p, schema, "checked the bench: tube in the rack", "op");
    REQUIRE_MESSAGE(sm.ok(), sm.error().message);
    for (AttrIndex a = 0; a < schema.size(); ++a) CHECK(sm->value(a) == kUnknown);
    HistoryFilter f;
    f.kind = RecordKind::Loss;
    const auto loss = sm->journal().history(f).value();
    REQUIRE(loss.size() == 1);
    CHECK(loss[0].who == "op");
    CHECK(loss[0].message.find("are missing") != std::string::npos);
    CHECK(loss[0].message.find("; accepted: checked the bench: tube in the rack") != std::string::npos);
    CHECK(formatRecord(loss[0]).find(" loss by op: records ") != std::string::npos);
  }
  auto sm = StateMachine::open(p, schema);  // the watermark follows the journal again
  REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  CHECK(sm->value(0) == kUnknown);
  sm = labseq::Error{ErrorCode::Invalid, "closed"};
  CHECK(StateMachine::acceptLoss(p, schema, "again", "op").error().code == ErrorCode::Invalid);  // nothing to accept
}

TEST_CASE("readers beside a writer process that keeps committing never report a false loss") {
  testing::TempDir dir;
  const Schema schema = testing::labSchema();
  const auto p = dir / "j.db";
  { REQUIRE(StateMachine::create(p, schema).ok()); }
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const int sink = ::open("/dev/null", O_WRONLY);  // the child's acknowledgements are not needed here
    if (sink < 0 || ::dup2(sink, 3) < 0) ::_exit(5);
    ::execl(LABSEQ_CRASH_CHILD, LABSEQ_CRASH_CHILD, p.c_str(), "11", "open", nullptr);
    ::_exit(6);
  }
  Seq seen = 0;
  for (int i = 0; i < 300; ++i) {
    auto reader = Journal::open(p, schema, Access::ReadOnly);
    if (!reader && reader.error().code == ErrorCode::InUse) continue;  // busy for a moment
    REQUIRE_MESSAGE(reader.ok(), reader.error().message);
    CHECK_MESSAGE(reader->loss().empty(), reader->loss());
    seen = std::max(seen, reader->lastSeq());
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  CHECK(seen > 10);  // the writer really committed meanwhile
}
