#pragma once
// The syntax tree of one .seq file. Names are views into the SourceFile, which outlives the tree.
//
// Statements are generic: a command word and a list of typed argument nodes. Which commands exist
// and what they take is not in the grammar but in the signature table (runtime/signature.hpp), so
// adding a builtin never touches the parser.
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "lang/source.hpp"
#include "lang/units.hpp"

namespace labseq::lang::ast {

struct Name {
  std::string_view text;
  Loc loc;
};

struct Quantity {
  double value = 0;    // already in SI units
  Dimension dim = Dimension::None;
  bool plainZero = false;  // a bare `0`, accepted for any dimension
  Loc loc;
};

// One factor of a position equation: `name`, `device.frame`, or an inverted one (from inv()).
struct Factor {
  Name name;
  Name member;  // empty unless `device.frame`
  bool inverse = false;
};

struct Assign {  // `attr=value` in checkstate, `fz=-5N` in a force clause
  Name key;
  Name valueName;   // used by checkstate
  Quantity valueQty;  // used by force clauses
  bool isQuantity = false;
};

enum class CmpOp : uint8_t { Less, LessEq, Greater, GreaterEq };

enum class ArgType : uint8_t {
  Quantity,  // 120mm, 0.5
  Product,   // a poseq or a single name (a one-factor product)
  Assign,    // a=v
  Clause,    // [CTRL, fz=-5N, ...]
  Compare,   // < <= > >=
  String,    // "text"
};

// Arguments, factors and clause items of a whole file live in three flat arrays of ast::File;
// the spans below view into them (set when the file is complete), so parsing a statement
// allocates nothing of its own.
struct Arg {
  ArgType type = ArgType::Quantity;
  Loc loc;
  Quantity qty;                      // Quantity
  std::span<const Factor> factors;   // Product
  Assign assign;                     // Assign
  Name clauseHead;                   // Clause: CTRL / ABORT
  std::span<const Assign> clauseItems;
  CmpOp cmp = CmpOp::Less;           // Compare
  std::string_view text;             // String (without quotes, escapes kept as written)
  uint32_t first = 0, count = 0;     // where factors / clauseItems are in the file's arrays

  // A product of exactly one plain factor is how a bare name arrives.
  bool isPlainName() const { return type == ArgType::Product && factors.size() == 1 && !factors[0].inverse && factors[0].member.text.empty(); }
  const Name& plainName() const { return factors[0].name; }
};

struct Statement {
  Name command;
  std::span<const Arg> args;
  Loc loc;  // the whole statement's line
  uint32_t firstArg = 0, argCount = 0;
};

struct Param {
  Name name;
  Name kind;
};

struct AttributeDecl {
  Name name;
  std::vector<Name> values;
  Name initial;
  bool reasonability = false;
};

struct ColorDecl {
  Name name;
  Name keyword;  // must be `angle`
  Quantity angle;
};

struct TrsfDecl {
  Name name;
  std::vector<Quantity> coords;  // x y z rx ry rz
  Loc loc;
};

struct DeviceDecl {
  Name name;
  std::vector<Statement> lines;  // station, frame, ... checked by the resolver
  Loc endLoc;
};

struct FunctionDecl {
  Name name;
  std::vector<Param> params;
  std::vector<Statement> body;
  Loc endLoc;
};

struct File {
  File() = default;
  File(File&&) = default;
  File& operator=(File&&) = default;
  File(const File&) = delete;  // the spans view into this file's own arrays
  File& operator=(const File&) = delete;

  std::vector<Arg> args;
  std::vector<Factor> factors;
  std::vector<Assign> clauseItems;
  std::vector<AttributeDecl> attributes;
  std::vector<ColorDecl> colors;
  std::vector<TrsfDecl> trsfs;
  std::vector<DeviceDecl> devices;
  std::vector<FunctionDecl> functions;
  // `restrict F REQUIRES ... CHANGES ...`: command = F, args as in checkstate.
  std::vector<Statement> restrictions;
};

}  // namespace labseq::lang::ast
