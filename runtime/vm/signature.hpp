#pragma once
// The typed signature of a script command. The checker validates every statement against these,
// and the compiler lowers arguments to operands of exactly these kinds, so a builtin reads its
// arguments without checking them again.
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "devices/common/units.hpp"

namespace labseq::vm {

enum class ArgKind : uint8_t {
  Number,     // a unit-less quantity (speed scale, count, gain)
  Length,
  Angle,
  Time,
  Force,
  Torque,
  Device,     // a device of the database
  Color,      // a declared color
  Trsf,       // a transform slot, passed by reference: the command may write it
  Coordspec,  // six quantities x y z rx ry rz, folded into a transform constant
  TrsfValue,  // settrsf's source: a coordspec or a transform
  Poseq,      // a position equation
  Keyword,    // one word of a fixed set (FREE|FULL, TRANS|ROT); the operand is its index
  String,     // "text"
  ForceCtrl,  // [CTRL, fz=-5N, ...]
  ForceAbort, // [ABORT, fz=15N, f=30N, ...]
  Symbol,     // any name (e.g. a sample label); the operand is a string constant
};

const char* argKindName(ArgKind k);
bool isScalarKind(ArgKind k);

// The dimension of a scalar kind's quantities; None for a plain number and every other kind.
constexpr units::Dimension dimensionOf(ArgKind k) {
  switch (k) {
    case ArgKind::Length: return units::Dimension::Length;
    case ArgKind::Angle: return units::Dimension::Angle;
    case ArgKind::Time: return units::Dimension::Time;
    case ArgKind::Force: return units::Dimension::Force;
    case ArgKind::Torque: return units::Dimension::Torque;
    default: return units::Dimension::None;
  }
}

struct ParamSpec {
  ArgKind kind;
  std::string label;                  // shown in diagnostics and docs: "device", "distance"
  bool optional = false;
  std::vector<std::string> keywords;  // for ArgKind::Keyword
};

// What the checker needs to know about a command beyond its arguments.
enum CommandFlags : uint8_t {
  kMoves = 1,        // moves the robot or a device: the checker warns (W-unguarded) when no checkstate guards it
  kPushSpeed = 2,    // pushspeed: counted for balance
  kPopSpeed = 4,     // popspeed
  kDrives = 8,       // drives the platform: what the robot measured where it stood lapses (docs/host.md)
};

struct Signature {
  std::string name;  // "move", or "mobile move" for a command with a sub-command word
  std::vector<ParamSpec> params;
  uint8_t flags = 0;
  std::string summary;  // one line for --help, docs and REPL completion
};

// The parts of a signature that compiled code depends on, as text: the name, each parameter's kind
// (with its keywords; "?" marks an optional one) and the flags, e.g.
// "selectslot device keyword(FREE|FULL) trsf flags=0". A program records it for every command so
// that a VM refuses to run code compiled against another table (Vm::load).
std::string signatureText(const Signature& s);

}  // namespace labseq::vm
