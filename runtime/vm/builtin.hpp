#pragma once
// How a command of the script language is bound to C++: a typed signature plus up to three entry
// points in the shape of BehaviorTree.CPP's stateful actions:
//   start   - read the arguments, validate, begin; returns Succeeded, Running or Failed
//   running - called by the runtime loop while the builtin is Running; returns the same
//   halted  - the invocation is being aborted while this builtin runs: stop in a controlled way
// The VM is suspended while a builtin is Running, so no native stack is held across a motion.
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "devices/common/action_status.hpp"
#include "runtime/vm/bytecode.hpp"
#include "runtime/vm/name_map.hpp"
#include "runtime/vm/signature.hpp"

namespace labseq::vm {

class Vm;
struct Frame;

// A fixed buffer for a failure message: writing it never allocates.
class ErrorText {
 public:
  void set(std::string_view text);
  void format(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
  std::string_view view() const { return {buf_, len_}; }
  bool empty() const { return len_ == 0; }
  void clear() { len_ = 0; buf_[0] = 0; }

 private:
  char buf_[512] = {};
  std::size_t len_ = 0;
};

// What a builtin sees of its call: typed accessors for its operands. The compiler proved each
// operand's kind against the signature, so these do no checking.
class CallContext {
 public:
  CallContext(Vm& vm, const Function& fn, const Operand* ops, uint8_t argc, void* self)
      : vm_(vm), fn_(fn), ops_(ops), argc_(argc), self_(self) {}

  uint8_t argc() const { return argc_; }
  // Optional parameters that were left out are simply absent: operands are in signature order,
  // so a builtin with optional parameters finds them by kind.
  ArgKind kind(int i) const { return ops_[i].kind; }
  int find(ArgKind k) const {
    for (int i = 0; i < argc_; ++i)
      if (ops_[i].kind == k) return i;
    return -1;
  }
  double number(int i) const;                // Number, Length, Angle, Time, Force, Torque (SI)
  uint32_t device(int i) const;              // Device index into Program::devices
  uint32_t color(int i) const;               // Color index into Program::colors
  uint32_t keyword(int i) const { return ops_[i].index; }
  Eigen::Isometry3d& trsf(int i) const;      // Trsf slot, writable
  Eigen::Isometry3d trsfValue(int i) const;  // Coordspec / TrsfValue / Trsf
  // Poseq evaluated now (device terms include the deviation); false with error() set if a device
  // parameter lacks the named frame.
  bool pose(int i, Eigen::Isometry3d& out) const;
  const ForceSpec& force(int i) const;       // ForceCtrl / ForceAbort
  std::string_view text(int i) const;        // String / Symbol

  Vm& vm() const { return vm_; }
  const Program& program() const;
  uint32_t line() const;
  template <class T> T& self() const { return *static_cast<T*>(self_); }
  ErrorText& error() const;

 private:
  Vm& vm_;
  const Function& fn_;
  const Operand* ops_;
  uint8_t argc_;
  void* self_;
};

// Per-invocation storage a long-running builtin may use between start and running; preallocated.
struct ActionSlot {
  alignas(16) unsigned char bytes[256];
  template <class T> T& as() {
    static_assert(sizeof(T) <= sizeof(bytes));
    return *reinterpret_cast<T*>(bytes);
  }
};

using StartFn = ActionStatus (*)(const CallContext&, ActionSlot&);
using RunningFn = ActionStatus (*)(const CallContext&, ActionSlot&);
using HaltedFn = void (*)(const CallContext&, ActionSlot&);

struct Builtin {
  Signature signature;
  StartFn start = nullptr;
  RunningFn running = nullptr;  // null: start never returns Running
  HaltedFn halted = nullptr;
  void* self = nullptr;         // the engine this builtin drives
};

// The values a scalar parameter accepts.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool minOpen = false;  // min itself is refused
  bool contains(double v) const { return (minOpen ? v > min : v >= min) && v <= max; }
  static Range atLeast(double low) {
    Range r;
    r.min = low;
    return r;
  }
  static Range overAtMost(double low, double high) {  // low < v <= high
    Range r;
    r.min = low;
    r.max = high;
    r.minOpen = true;
    return r;
  }
};

// A device-block key and what its value (the line after the key) must be.
struct DeviceKey {
  std::string name;
  bool quantity = false;                          // a number of dimension `dim` (None: a plain number)
  units::Dimension dim = units::Dimension::None;
  std::vector<std::string> words;                 // one of these words (empty: any text)
};

// The registry of commands. Names are unique; a registration with a wrong signature is a
// programming error reported at registration, not at run time.
class BuiltinTable {
 public:
  uint16_t add(Builtin builtin);
  const Builtin* find(std::string_view name) const;
  int indexOf(std::string_view name) const;
  // `word sub`, without building the string: -1 if there is no such command.
  int indexOf(std::string_view word, std::string_view sub) const;
  const Builtin& at(uint16_t index) const { return entries_[index]; }
  std::size_t size() const { return entries_.size(); }
  const std::vector<Builtin>& all() const { return entries_; }
  // Command words that take a sub-command (`mobile move`): the first word is looked up here.
  // A word is either a command or takes sub-commands, never both.
  bool hasSubcommands(std::string_view word) const;
  // Device-block keys the lab's engines understand, besides station/base/frame; a key may say
  // what its value must be, for the checker to tell before the lab reads it.
  void addDeviceKey(std::string key) { addDeviceKey(DeviceKey{std::move(key), false, units::Dimension::None, {}}); }
  void addDeviceKey(DeviceKey key) {
    deviceKeys_.push_back(key.name);
    deviceKeySpecs_.push_back(std::move(key));
  }
  const std::vector<std::string>& deviceKeys() const { return deviceKeys_; }
  const DeviceKey* deviceKey(std::string_view name) const {
    for (const auto& k : deviceKeySpecs_)
      if (k.name == name) return &k;
    return nullptr;
  }
  // The values a scalar parameter takes when the builtin refuses the others whatever the state
  // (pushspeed's scale, wait's time): the checker refuses a constant outside it before anything runs.
  void setRange(std::string_view command, std::size_t param, Range range);
  const Range* range(uint16_t builtin, std::size_t param) const {
    for (const auto& r : ranges_)  // a handful
      if (r.builtin == builtin && r.param == param) return &r.range;
    return nullptr;
  }
  // Rebinds the engine pointer of every builtin (the same table over another simulated world).
  void setSelf(std::string_view name, void* self);

 private:
  std::vector<Builtin> entries_;
  // Every name ("move", "mobile move") to its index, and every word that takes a sub-command
  // ("mobile") to kSubcommandWord.
  static constexpr uint16_t kSubcommandWord = 0xFFFF;
  NameMap<std::string, uint16_t> byName_;
  std::vector<std::string> deviceKeys_;
  std::vector<DeviceKey> deviceKeySpecs_;
  struct ParamRange {
    uint16_t builtin;
    std::size_t param;
    Range range;
  };
  std::vector<ParamRange> ranges_;
};

}  // namespace labseq::vm
