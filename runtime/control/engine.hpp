#pragma once
// The runtime loop below every transport (docs/server.md "Threads", docs/sila.md): one thread owns
// the labseq::Runtime (the one host: its policy is there, not here) and steps the robot once per
// tick. The transports (the JSON-RPC server, the SiLA 2 server) talk to it only through lock-free rings:
//   commands  transports -> loop   one MpscRing (any producer; the loop drains at most 64 per tick)
//   events    loop -> transport    one SpscRing per channel (replies, status snapshots, progress,
//                                  execution changes): every channel sees every event
// plus an eventfd per channel the loop writes (a non-blocking syscall) so that transport wakes up,
// and an atomic flag for the emergency stop that the loop tests before every robot poll.
// Tickets (newTicket) are unique across transports: each keeps the replies to its own and skips
// the others'. The loop never waits for a transport: a full event ring keeps events in a loop-side
// overflow list that is retried next tick.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "builtins/robot.hpp"
#include "runtime/labseq.hpp"
#include "devices/common/spsc_ring.hpp"
#include "runtime/control/control_lock.hpp"
#include "runtime/control/errors.hpp"
#include "runtime/control/mpsc_ring.hpp"

namespace labseq::control {

enum class CmdKind : uint8_t { Invoke, Exec, Pause, Resume, Step, Abort, EStop, EStopReset, Reload, StateSet, Shutdown };

struct Command {
  CmdKind kind = CmdKind::Invoke;
  uint64_t ticket = 0;            // the reply carries it back
  std::string function;           // Invoke: the function; Exec: the source lines
  std::vector<std::string> args;
  std::string text;               // reason / attribute
  std::string value;              // StateSet: value
  std::string who;                // the client (for the journal)
  bool flag = false;              // Step: on/off
  double speed = 1;               // Exec: speed scale (pushspeed) around the lines
};

enum class EvKind : uint8_t { Reply, Status, Progress, Execution, Program, Notice };

struct Event {
  EvKind kind = EvKind::Reply;
  uint64_t ticket = 0;
  bool ok = true;
  RpcError error;                 // Reply with !ok
  json body;                      // Reply result, Status snapshot, Progress, Execution record
  std::shared_ptr<const vm::Program> program;  // Program
};

struct EngineOptions {
  Runtime::Options runtime;         // the host (its scratchDir: where operator lines are written; empty = no exec)
  double tick = 0.01;             // s per loop tick (one robot poll); 0 = unpaced (as fast as possible)
  double progressInterval = 0.1;  // s between progress notifications while running
  int realtimePriority = 0;       // >0: run the loop thread SCHED_FIFO at this priority (if permitted)
};

// A tick is a *motion tick* when a command was running before it and still runs after it (the
// robot is moving): its deadline is the next tick. Ticks at a statement boundary (a command
// ended or started, a checkstate or a return journaled durably) are counted apart: the robot is
// at rest there, between two commands.
// Work per tick in 50 us buckets up to 100 ms (the last bucket holds everything above): written by
// the loop (relaxed adds), read by anyone for percentiles; snapshot two and subtract for a window.
struct WorkHistogram {
  static constexpr uint64_t kBucketUs = 50;
  static constexpr std::size_t kBuckets = 2000;
  std::array<std::atomic<uint64_t>, kBuckets> counts{};
  void add(uint64_t us) { counts[std::min<uint64_t>(us / kBucketUs, kBuckets - 1)].fetch_add(1, std::memory_order_relaxed); }
  std::vector<uint64_t> snapshot() const;
};
// The upper bound (us) of the bucket that holds the p-quantile (0 < p <= 1) of `counts`; 0 if empty.
uint64_t percentileUs(const std::vector<uint64_t>& counts, double p);

struct LoopStats {
  std::atomic<uint64_t> ticks{0}, runningTicks{0}, motionTicks{0}, misses{0}, maxWorkUs{0}, maxLateUs{0}, overflow{0};
  std::atomic<uint64_t> boundaryTicks{0}, boundaryOverruns{0}, maxBoundaryWorkUs{0};
  WorkHistogram motionWork, boundaryWork;
};

class Engine {
 public:
  Engine(EngineOptions options, builtins::Robot& robot, vm::Host& frames);
  ~Engine();

  // On the caller's thread, before start(): opens the runtime, binds the robot, recovers
  // executions from the journal. False with `why`.
  bool open(std::string& why);
  void start();
  void stop();  // asks the loop to end (aborting what runs) and joins it

  // Any thread. False if the ring is full (the caller answers kOverloaded).
  bool submit(Command&& c) { return commands_.push(std::move(c)); }
  // Any thread: a ticket no other transport uses.
  uint64_t newTicket() { return nextTicket_.fetch_add(1, std::memory_order_relaxed); }
  static constexpr int kMaxChannels = 4;
  // Any thread but the loop's, once per transport: its event channel, or -1 when all are taken.
  // When it returns, the channel holds the current status, the program and the executions
  // recovered at open() (a running loop puts them there at its next tick; this waits for it).
  int openChannel();
  // The one thread of the channel's transport.
  bool poll(int channel, Event& e) { return channels_[channel].ring.pop(e); }
  // Any thread: the loop halts the robot before its next poll, and latches the stop.
  void requestEstop() { estop_.store(true, std::memory_order_release); }
  int eventFd(int channel) const { return channels_[channel].eventFd; }
  const LoopStats& stats() const { return stats_; }
  // The one control lock of every transport (not the loop's: it never looks at it).
  ControlLock& controlLock() { return lock_; }
  // The commands the scripts are checked against (after open()).
  const vm::BuiltinTable& builtins() const { return rt_->builtins(); }
  double tick() const { return options_.tick; }
  // After open(), fixed from then on (any thread): the journal's file and attribute schema, for
  // readers that must not run on the loop (the server's `journal` method opens its own reader).
  const std::filesystem::path& journalPath() const { return journalPath_; }
  const state::Schema& journalSchema() const { return *journalSchema_; }
  // Whether the loop thread got its real-time priority (false if not asked for or not permitted).
  bool realtime() const { return realtime_.load(); }

 private:
  struct Exec;
  static void observe(void* self, const vm::Event& e);
  void loop();
  void handle(Command& c);
  void reply(uint64_t ticket, json result);
  void replyError(uint64_t ticket, int code, std::string message, json data = nullptr);
  void emit(Event&& e);
  void flushEvents();
  void welcomeChannels();
  void beginInvocation(uint64_t ticket, const RunRequest& request);
  void afterStep(vm::RunState st);
  void finish(vm::RunState st);
  void doEstop(const std::string& reason, const std::string& who = {});
  void abortRunning(const std::string& reason, const std::string& who = {});
  json statusJson();
  json executionJson(const Exec& x) const;
  json diagnosticsJson() const;
  json attributesJson() const;
  void publishProgram();
  void recover();
  std::string sourceLine(uint32_t function, uint32_t line) const;

  EngineOptions options_;
  builtins::Robot& robot_;
  vm::Host& frames_;
  std::unique_ptr<Runtime> rt_;
  std::filesystem::path journalPath_;
  std::optional<state::Schema> journalSchema_;
  MpscRing<Command, 1024> commands_;
  struct Channel {
    SpscRing<Event, 4096> ring;
    std::deque<Event> overflow;  // loop side only
    int eventFd = -1;
    bool signalled = false;
  };
  std::array<Channel, kMaxChannels> channels_;
  std::mutex openMu_;               // transports opening channels at once (never the loop)
  std::atomic<int> opened_{0};      // channels handed out
  std::atomic<int> welcomed_{0};    // written by the loop (or before it runs): channels that got their first snapshot
  std::vector<Event> recovered_;    // the executions recovered at open(), for every channel
  std::atomic<uint64_t> nextTicket_{1};
  std::atomic<bool> estop_{false}, quit_{false}, realtime_{false};
  std::thread thread_;
  LoopStats stats_;
  ControlLock lock_;

  std::unique_ptr<Exec> exec_;  // the running execution, if any
  bool paused_ = false, stepMode_ = false;
  uint64_t pauses_ = 0;  // statement boundaries paused at in step mode (progress.pause): each one is prompted once
  bool latched_ = false;
  bool estopPending_ = false;  // halted by requestEstop; its command (who, why) journals it this tick
  std::string latchReason_;
  bool statusDirty_ = true;
  bool boundary_ = false;  // this tick crossed a statement boundary
  std::chrono::steady_clock::time_point lastProgress_{};
  std::shared_ptr<const vm::Program> published_;
  std::vector<double> knownStepSeconds_;  // per function index: last measured wall duration (0 = unknown)
};

}  // namespace labseq::control
