#include "devices/arm/realtime_loop.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace labseq::arm {

namespace {
constexpr long kNs = 1'000'000'000L;
void addNs(timespec& t, long ns) {
  t.tv_nsec += ns;
  while (t.tv_nsec >= kNs) {
    t.tv_nsec -= kNs;
    ++t.tv_sec;
  }
}
double diffUs(const timespec& a, const timespec& b) {  // a - b
  return static_cast<double>(a.tv_sec - b.tv_sec) * 1e6 + static_cast<double>(a.tv_nsec - b.tv_nsec) * 1e-3;
}
}  // namespace

RealtimeLoop::RealtimeLoop(ArmController& c, double periodS, int priority)
    : controller_(c), periodNs_(static_cast<long>(periodS * 1e9)), priority_(priority) {}

RealtimeLoop::~RealtimeLoop() { stop(); }

std::string RealtimeLoop::start() {
  if (running_.load()) return "";
  std::string warning;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    warning += std::string("mlockall failed (") + std::strerror(errno) + "), memory may page; ";
  running_.store(true);
  thread_ = std::thread([this] { run(); });
  sched_param sp{};
  sp.sched_priority = priority_;
  const int rc = pthread_setschedparam(thread_.native_handle(), SCHED_FIFO, &sp);
  realtime_ = rc == 0;
  if (!realtime_)
    warning += std::string("SCHED_FIFO refused (") + std::strerror(rc) + "), running with normal scheduling";
  if (!warning.empty()) std::fprintf(stderr, "labseq arm: warning: %s\n", warning.c_str());
  return warning;
}

void RealtimeLoop::stop() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
}

void RealtimeLoop::run() {
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  ArmCommand cmd;
  ArmTelemetry tel;
  while (running_.load(std::memory_order_acquire)) {
    addNs(next, periodNs_);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    timespec woke{};
    clock_gettime(CLOCK_MONOTONIC, &woke);
    const double lat = diffUs(woke, next);
    ++hist_[static_cast<size_t>(std::min(lat < 0 ? 0.0 : lat, static_cast<double>(hist_.size() - 1)))];
    if (lat > maxLatencyUs_) maxLatencyUs_ = lat;

    tel.rejected = false;
    if (commands_.pop(cmd)) {
      tel.rejected = cmd.type == ArmCommand::Type::Motion ? !controller_.load(cmd.motion)
                                                          : !controller_.loadGripper(cmd.close);
    }
    tel.state = controller_.step();
    tel.cycle = ++cycles_;
    tel.q = controller_.joints();
    tel.wrench = controller_.wrench();
    std::memcpy(tel.message.data(), controller_.message(), tel.message.size());  // same size as the controller's
    telemetry_.push(tel);  // dropped if nobody reads: the history is advisory
    latest_.write(tel);

    timespec done{};
    clock_gettime(CLOCK_MONOTONIC, &done);
    const double stepUs = diffUs(done, woke);
    if (stepUs > maxStepUs_) maxStepUs_ = stepUs;
    timespec deadline = next;
    addNs(deadline, periodNs_);
    if (diffUs(done, deadline) > 0) {
      ++overruns_;
      next = done;  // resynchronise instead of bursting to catch up
    }
  }
}

LoopStats RealtimeLoop::stats() const {
  LoopStats s;
  s.cycles = cycles_;
  s.overruns = overruns_;
  s.maxLatencyUs = maxLatencyUs_;
  s.maxStepUs = maxStepUs_;
  uint64_t total = 0;
  for (uint32_t h : hist_) total += h;
  const auto pct = [&](double p) {
    uint64_t acc = 0;
    for (size_t i = 0; i < hist_.size(); ++i) {
      acc += hist_[i];
      if (static_cast<double>(acc) >= p * static_cast<double>(total)) return static_cast<double>(i) + 0.5;
    }
    return static_cast<double>(hist_.size());
  };
  if (total > 0) {
    s.p50LatencyUs = pct(0.5);
    s.p99LatencyUs = pct(0.99);
    s.p999LatencyUs = pct(0.999);
  }
  return s;
}

}  // namespace labseq::arm
