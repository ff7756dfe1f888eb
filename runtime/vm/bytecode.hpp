#pragma once
// The bytecode: one fixed-size instruction format, every opcode listed once below with its
// operands. Everything the compiler could resolve is resolved: names are indices, quantities are
// SI doubles, coordspecs are Eigen isometries, position equations are lists of typed factors.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "devices/common/force_spec.hpp"
#include "runtime/vm/signature.hpp"

namespace labseq::vm {

// X(name, operands, effect). Instr fields: a (8 bit), b (16 bit), c (32 bit).
// `ops[c..]` means the function's operand array starting at c (see Operand).
#define LABSEQ_OPCODES(X)                                                                                  \
  X(CHECKSTATE, "-",                       "test the function's REQUIRES against the live state; refuse the invocation if any fails") \
  X(BUILTIN,    "a=argc b=builtin c=ops",  "start builtin b with a operands ops[c..]; suspend the VM while it runs")          \
  X(CALL,       "a=argc b=function c=ops", "call function b with a arguments ops[c..] bound to its parameters")              \
  X(CALLIF,     "a=argc b=function c=ops", "ops[c]=trsf, ops[c+1]=limit (extra: TRANS/ROT and comparison); call b with ops[c+2..] if true") \
  X(SETTRSF,    "c=ops",                   "ops[c] (a transform slot) = ops[c+1] (a transform constant or slot)")           \
  X(MULTTRSF,   "c=ops",                   "ops[c] = ops[c] * ops[c+1]")                                                     \
  X(RET,        "-",                       "return to the caller; apply the function's CHANGES if it has a rule")

enum class Op : uint8_t {
#define LABSEQ_OP_ENUM(name, operands, effect) name,
  LABSEQ_OPCODES(LABSEQ_OP_ENUM)
#undef LABSEQ_OP_ENUM
};

const char* opName(Op op);
const char* opOperands(Op op);
const char* opEffect(Op op);

struct Instr {
  Op op;
  uint8_t a = 0;
  uint16_t b = 0;
  uint32_t c = 0;
};
static_assert(sizeof(Instr) == 8, "instructions are 8 bytes");

// Where an operand's value comes from.
enum class Source : uint8_t {
  Const,      // index into the program's constant table of its kind (numbers, trsfs, strings, ...)
  Param,      // index of the current frame's parameter
  GlobalTrsf, // index of a global transform slot
  LocalTrsf,  // index of a newtrsf slot of the current frame
};

struct Operand {
  Source source;
  ArgKind kind;
  uint8_t extra = 0;  // CALLIF: bit 0 = ROT (else TRANS), bits 1-2 = comparison
  uint8_t pad = 0;
  uint32_t index = 0;
};
static_assert(sizeof(Operand) == 8, "operands are 8 bytes");

enum class Compare : uint8_t { Less, LessEq, Greater, GreaterEq };

// One factor of a position equation, resolved.
struct PoseFactor {
  enum class Kind : uint8_t { Trsf, Device, DeviceFrame } kind;
  Source source;       // Trsf: GlobalTrsf/LocalTrsf/Param/Const; Device*: Const or Param
  bool inverse = false;
  uint32_t index = 0;  // slot, constant, parameter or device index
  uint32_t frame = 0;  // DeviceFrame: frame index of a constant device, or a string constant (name) for a parameter
};

struct Poseq {
  uint32_t first = 0, count = 0;  // range in Program::poseFactors
};

struct Rule {  // a function's checkstate: attribute/value indices
  std::vector<std::pair<uint16_t, uint16_t>> requires_;
  std::vector<std::pair<uint16_t, uint16_t>> changes;
};

struct Attribute {
  std::string name;
  std::vector<std::string> values;
  uint16_t initial = 0;
  bool reasonability = false;
};

struct DeviceFrameDef {
  std::string name;
  Eigen::Isometry3d pose;
};

struct Device {
  std::string name;
  bool hasStation = false;
  double station[3] = {0, 0, 0};  // x, y, phi in the lab map
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();  // the device in the arm base frame, platform at its station
  std::vector<DeviceFrameDef> frames;  // named sub-frames, relative to `frame`
  std::vector<std::pair<std::string, std::string>> properties;  // other device lines, for the lab's engines
};

struct Color {
  std::string name;
  double angle = 0;  // radians, in the U/V plane
};

struct ParamInfo {
  std::string name;
  ArgKind kind;
};

// A compiled function owns its code and constant pools, so that one edited file recompiles only
// its own functions and nothing else is relinked.
struct Function {
  std::string name;
  std::string file;
  uint32_t line = 0;
  std::vector<ParamInfo> params;
  std::vector<Instr> code;
  std::vector<uint32_t> lines;  // source line of each instruction
  std::vector<uint16_t> cols;   // and its column, for diagnostics about a call
  std::vector<Operand> operands;
  std::vector<double> numbers;
  std::vector<Eigen::Isometry3d> trsfConsts;
  std::vector<std::string> strings;
  std::vector<PoseFactor> poseFactors;
  std::vector<Poseq> poseqs;
  std::vector<ForceSpec> forceSpecs;
  std::vector<std::string> localTrsfNames;
  std::vector<uint32_t> callees;  // function indices, for the call graph
  bool hasRule = false;           // has a checkstate
  Rule rule;                      // its checkstate, merged with any `restrict` declarations for it
};

// Everything the VM needs to run any function of a script database.
struct Program {
  std::vector<Attribute> attributes;
  std::vector<Device> devices;
  std::vector<Color> colors;
  std::vector<std::string> globalTrsfNames;
  std::vector<Eigen::Isometry3d> globalTrsfInit;
  std::vector<std::shared_ptr<const Function>> functions;
  std::vector<std::string> builtinNames;  // index = builtin id the code refers to
  std::vector<uint8_t> builtinFlags;      // their signatures' CommandFlags
  std::vector<std::string> builtinSignatures;  // signatureText() of each, checked by Vm::load
  uint32_t maxParams = 0, maxLocalTrsfs = 0;

  int findFunction(std::string_view name) const;
  int findDevice(std::string_view name) const;
  int findAttribute(std::string_view name) const;
};

}  // namespace labseq::vm
