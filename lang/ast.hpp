#pragma once
// The syntax tree of one .seq file. Names are views into the SourceFile, which outlives the tree.
//
// Statements are generic: a command word and a list of typed argument nodes. Which commands exist
// and what they take is not in the grammar but in the signature table (runtime/vm/signature.hpp), so
// adding a builtin never touches the parser.
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "devices/common/units.hpp"
#include "lang/source.hpp"

namespace labseq::lang {
using units::Dimension;  // quantities carry a dimension of the one units table
}  // namespace labseq::lang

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
  Name,      // a bare name: text and loc (also a position equation of one plain factor)
  Product,   // a position equation: a * b, dev.frame, inv(a)
  Assign,    // a=v
  Clause,    // [CTRL, fz=-5N, ...]
  Compare,   // < <= > >=
  String,    // "text"
};

// One argument, 64 bytes: a file holds a few for every line, so its size is the parser's memory
// traffic. What a type does not use stays zero. Factors (Product) and assignments (Assign: one;
// Clause: its items) live in the flat arrays of ast::File; the accessors view into them once the
// file is complete.
struct Arg {
  ArgType type = ArgType::Quantity;
  CmpOp cmp = CmpOp::Less;             // Compare
  Dimension dim = Dimension::None;     // Quantity
  bool plainZero = false;              // Quantity: a bare `0`
  uint32_t count = 0;                  // factors / assignments
  Loc loc;
  double number = 0;                   // Quantity, in SI units
  uint32_t first = 0;                  // where the factors / assignments start in the file's arrays
  std::string_view text;               // Name; String (without quotes, escapes as written); Clause: its head
  union {
    const Factor* factorData = nullptr;  // Product
    const Assign* assignData;            // Assign, Clause
  };

  Quantity quantity() const { return Quantity{number, dim, plainZero, loc}; }
  std::span<const Factor> factors() const { return type == ArgType::Product ? std::span<const Factor>(factorData, count) : std::span<const Factor>(); }
  std::span<const Assign> clauseItems() const { return type == ArgType::Clause ? std::span<const Assign>(assignData, count) : std::span<const Assign>(); }
  const Assign& assign() const { return assignData[0]; }  // type == Assign
  bool isPlainName() const { return type == ArgType::Name; }
  Name plainName() const { return Name{text, loc}; }
};
static_assert(sizeof(Arg) == 64, "Arg is sized for the parser's memory traffic; see above");

struct Statement {
  Name command;  // its location is the statement's
  std::span<const Arg> args;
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

// A block's statements are a range of File::statements (viewed once the file is complete).
struct DeviceDecl {
  Name name;
  std::span<const Statement> lines;  // station, frame, ... checked by the resolver
  Loc endLoc;
  uint32_t firstLine = 0, lineCount = 0;
};

struct FunctionDecl {
  Name name;
  std::vector<Param> params;
  std::span<const Statement> body;
  Loc endLoc;
  uint32_t firstStatement = 0, statementCount = 0;
  bool headerBroken = false;  // a syntax error in its header (reported): declared, its body not compiled
};

struct File {
  File() = default;
  File(File&&) = default;
  File& operator=(File&&) = default;
  File(const File&) = delete;  // the spans view into this file's own arrays
  File& operator=(const File&) = delete;

  std::vector<Arg> args;
  std::vector<Factor> factors;
  std::vector<Assign> assigns;  // of Assign arguments (one each) and of clauses (their items)
  std::vector<Statement> statements;  // of every device and function block, in order
  std::vector<AttributeDecl> attributes;
  std::vector<ColorDecl> colors;
  std::vector<TrsfDecl> trsfs;
  std::vector<DeviceDecl> devices;
  std::vector<FunctionDecl> functions;
  // `restrict F REQUIRES ... CHANGES ...`: command = F, args as in checkstate.
  std::vector<Statement> restrictions;
};

}  // namespace labseq::lang::ast
