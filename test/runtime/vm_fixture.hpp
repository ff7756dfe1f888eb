#pragma once
// A test world for the VM: a few builtins that record what they saw into fixed arrays (no heap),
// a Host, a StateGate over a fixed attribute array, and a helper compiling scripts from a temp dir.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "lang/diagnostics.hpp"
#include "runtime/database.hpp"
#include "runtime/vm/vm.hpp"

namespace labseq::test {

struct Record {
  int noop = 0;
  int starts = 0, polls = 0, halted = 0;
  int failing = 0;
  double numbers[16] = {};
  int numberCount = 0;
  uint32_t devices[16] = {};
  int deviceCount = 0;
  Eigen::Isometry3d trsfs[16];
  int trsfCount = 0;
  char symbol[32] = {};
  void reset() { *this = Record{}; }
};
inline Record rec;

struct PollState {
  int remaining;
};

inline ActionStatus noopStart(const vm::CallContext&, vm::ActionSlot&) {
  ++rec.noop;
  return ActionStatus::Succeeded;
}
// poll N: Running for N polls after start.
inline ActionStatus pollStart(const vm::CallContext& c, vm::ActionSlot& slot) {
  ++rec.starts;
  slot.as<PollState>().remaining = static_cast<int>(c.number(0));
  return slot.as<PollState>().remaining > 0 ? ActionStatus::Running : ActionStatus::Succeeded;
}
inline ActionStatus pollRunning(const vm::CallContext&, vm::ActionSlot& slot) {
  ++rec.polls;
  return --slot.as<PollState>().remaining > 0 ? ActionStatus::Running : ActionStatus::Succeeded;
}
inline void pollHalted(const vm::CallContext&, vm::ActionSlot&) { ++rec.halted; }
inline ActionStatus failStart(const vm::CallContext& c, vm::ActionSlot&) {
  ++rec.failing;
  c.error().format("failing at line %u", c.line());
  return ActionStatus::Failed;
}
// setz t d: t.translation().z() = d (writes through the reference).
inline ActionStatus setzStart(const vm::CallContext& c, vm::ActionSlot&) {
  c.trsf(0).translation().z() = c.number(1);
  return ActionStatus::Succeeded;
}
inline ActionStatus gettStart(const vm::CallContext& c, vm::ActionSlot&) {
  if (rec.trsfCount < 16) rec.trsfs[rec.trsfCount++] = c.trsfValue(0);
  return ActionStatus::Succeeded;
}
inline ActionStatus numStart(const vm::CallContext& c, vm::ActionSlot&) {
  if (rec.numberCount < 16) rec.numbers[rec.numberCount++] = c.number(0);
  return ActionStatus::Succeeded;
}
inline ActionStatus devStart(const vm::CallContext& c, vm::ActionSlot&) {
  if (rec.deviceCount < 16) rec.devices[rec.deviceCount++] = c.device(0);
  return ActionStatus::Succeeded;
}
inline ActionStatus poseStart(const vm::CallContext& c, vm::ActionSlot&) {
  Eigen::Isometry3d t;
  if (!c.pose(0, t)) return ActionStatus::Failed;
  if (rec.trsfCount < 16) rec.trsfs[rec.trsfCount++] = t;
  return ActionStatus::Succeeded;
}
// noop3 scale distance label: the (Number, Length, Symbol) signature of the VM benchmark.
inline ActionStatus noop3Start(const vm::CallContext& c, vm::ActionSlot&) {
  ++rec.noop;
  rec.numbers[0] = c.number(0) + c.number(1);
  std::string_view s = c.text(2);
  std::memcpy(rec.symbol, s.data(), std::min<std::size_t>(s.size(), sizeof rec.symbol - 1));
  return ActionStatus::Succeeded;
}

inline vm::ParamSpec spec(vm::ArgKind k, const char* label) { return vm::ParamSpec{k, label, false, {}}; }

inline vm::BuiltinTable& testTable() {
  static vm::BuiltinTable table = [] {
    using K = vm::ArgKind;
    vm::BuiltinTable t;
    auto add = [&](vm::Signature sig, vm::StartFn start, vm::RunningFn running = nullptr, vm::HaltedFn halted = nullptr) {
      vm::Builtin b;
      b.signature = std::move(sig);
      b.start = start;
      b.running = running;
      b.halted = halted;
      t.add(std::move(b));
    };
    add({"noop", {}, 0, "nothing"}, noopStart);
    add({"poll", {spec(K::Number, "polls")}, vm::kMoves, "Running for N polls"}, pollStart, pollRunning, pollHalted);
    add({"failing", {}, 0, "fails"}, failStart);
    add({"setz", {spec(K::Trsf, "transform"), spec(K::Length, "z")}, 0, "sets z"}, setzStart);
    add({"gett", {spec(K::Trsf, "transform")}, 0, "records a transform"}, gettStart);
    add({"num", {spec(K::Length, "value")}, 0, "records a length"}, numStart);
    add({"dev", {spec(K::Device, "device")}, 0, "records a device"}, devStart);
    add({"pose", {spec(K::Poseq, "pose")}, 0, "records a position equation"}, poseStart);
    add({"noop3", {spec(K::Number, "scale"), spec(K::Length, "distance"), spec(K::Symbol, "label")}, 0, "bench"}, noop3Start);
    return t;
  }();
  return table;
}

// Device i sits at x = i metres.
class TestHost : public vm::Host {
 public:
  Eigen::Isometry3d deviceFrame(uint32_t device) override {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation().x() = device;
    return t;
  }
};

class TestGate : public vm::StateGate {
 public:
  static constexpr int kUnknown = 0xffff;
  uint16_t state[8] = {};
  bool refuseAll = false;
  vm::Durability durability = vm::Durability::Durable;  // what durable() answers
  int requires_ = 0, completes = 0, interrupts = 0, durableAsked = 0;
  uint32_t lastInterrupted = 0xffffffff, lastCompleted = 0xffffffff;
  char why[128] = {};

  bool require(uint32_t function, const vm::Rule& rule, vm::ErrorText& whyText) override {
    ++requires_;
    if (refuseAll) {
      whyText.format("refused function %u", function);
      return false;
    }
    for (auto [attr, value] : rule.requires_)
      if (state[attr] != value) {
        whyText.format("attribute %u is %u, required %u", attr, state[attr], value);
        return false;
      }
    return true;
  }
  vm::Durability durable(vm::ErrorText& whyText) override {
    ++durableAsked;
    if (durability == vm::Durability::Failed) whyText.set("the journal cannot be written: disk full");
    return durability;
  }
  void complete(uint32_t function, const vm::Rule& rule) override {
    ++completes;
    lastCompleted = function;
    for (auto [attr, value] : rule.changes) state[attr] = value;
  }
  void interrupted(uint32_t function, const vm::Rule& rule, std::string_view reason) override {
    ++interrupts;
    lastInterrupted = function;
    for (auto [attr, value] : rule.changes) state[attr] = kUnknown;
    std::size_t n = std::min(reason.size(), sizeof why - 1);
    std::memcpy(why, reason.data(), n);
    why[n] = 0;
  }
};

// Compiles `text` (one file) with the test builtins; fails the test with the diagnostics if it has errors.
inline std::shared_ptr<const vm::Program> compile(const std::string& text) {
  char tmpl[] = "/tmp/labseq_vm_XXXXXX";
  const char* d = ::mkdtemp(tmpl);
  REQUIRE(d != nullptr);
  std::string dir = d;
  {
    std::ofstream out(dir + "/t.seq");
    out << text;
  }
  Database db({dir}, testTable());
  bool ok = db.refresh();
  std::ostringstream diag;
  lang::printDiagnostics(diag, db.sources(), db.diagnostics(), lang::DiagnosticFormat::Text);
  INFO(diag.str());
  REQUIRE(ok);
  auto program = db.program();
  std::filesystem::remove_all(dir);
  return program;
}

inline uint32_t fn(const vm::Program& p, const char* name) {
  int i = p.findFunction(name);
  REQUIRE(i >= 0);
  return static_cast<uint32_t>(i);
}

}  // namespace labseq::test
