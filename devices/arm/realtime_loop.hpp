#pragma once
// Runs ArmController::step() at a fixed rate (1 kHz default) on a dedicated thread: SCHED_FIFO
// and mlockall when the system allows it (otherwise a logged warning and normal scheduling),
// absolute-deadline sleeps, no locks or allocation inside the loop. Other threads talk to it
// through lock-free SPSC rings: commands in, telemetry out. estop()/halt() bypass the ring so a
// full queue can never delay them. While the loop runs, only the loop thread touches the
// controller: read its state through poll(), plan with the controller's (immutable) planner().
#include "devices/arm/controller.hpp"
#include "devices/common/spsc_ring.hpp"
#include "devices/arm/triple_buffer.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

namespace labseq::arm {

struct ArmCommand {
  enum class Type : uint8_t { Motion, Gripper } type = Type::Motion;
  Motion motion{};
  bool close = false;
};

struct ArmTelemetry {
  uint64_t cycle = 0;
  ActionStatus state = ActionStatus::Idle;
  Joints q = Joints::Zero();
  Vector6 wrench = Vector6::Zero();
  bool rejected = false;  // the command taken this cycle could not start (see message)
  std::array<char, ArmController::kMessageSize> message{};  // the controller's last failure / refusal text
};

struct LoopStats {
  uint64_t cycles = 0;
  uint64_t overruns = 0;       // periods where the step finished after the next deadline
  double maxLatencyUs = 0;   // wake-up latency (actual wake - deadline)
  double p50LatencyUs = 0, p99LatencyUs = 0, p999LatencyUs = 0;
  double maxStepUs = 0;
};

class RealtimeLoop {
 public:
  RealtimeLoop(ArmController& c, double periodS = 0.001, int priority = 80);
  ~RealtimeLoop();
  // Starts the thread; returns a warning ("" if SCHED_FIFO and mlockall both worked).
  std::string start();
  void stop();
  bool submit(const ArmCommand& cmd) { return commands_.push(cmd); }
  // Every cycle's telemetry, oldest first; when nobody reads for 256 cycles new entries are dropped.
  bool poll(ArmTelemetry& t) { return telemetry_.pop(t); }
  // The most recent cycle's telemetry, never stale because of a full ring.
  ArmTelemetry latest() { return latest_.read(); }
  void estop() { controller_.estop(); }
  void halt() { controller_.halt(); }
  LoopStats stats() const;  // call after stop()
  bool realtime() const { return realtime_; }

 private:
  void run();
  ArmController& controller_;
  long periodNs_;
  int priority_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  bool realtime_ = false;
  SpscRing<ArmCommand, 8> commands_;
  SpscRing<ArmTelemetry, 256> telemetry_;
  TripleBuffer<ArmTelemetry> latest_;
  // Wake-up latency histogram in 1 us bins, the last bin catches everything above.
  std::array<uint32_t, 5001> hist_{};
  uint64_t cycles_ = 0, overruns_ = 0;
  double maxLatencyUs_ = 0, maxStepUs_ = 0;
};

}  // namespace labseq::arm
