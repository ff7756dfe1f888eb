#pragma once
// What the parser's actions call: builds an ast::File into flat arrays as tokens arrive, so the
// parser's semantic values stay small (names and quantities) and nothing is moved twice.
//
// A line's arguments, a product's factors and a clause's items are appended to the file's arrays
// as they are parsed; where each one starts is remembered when the previous one ends, so the
// grammar needs no "begin" actions (each would be one more parser reduction a line).
#include "lang/ast.hpp"

namespace labseq::lang {

class AstBuilder {
 public:
  explicit AstBuilder(ast::File& out) : out_(out) {}

  // Declarations
  void beginList() { names_.clear(); quantities_.clear(); params_.clear(); }
  void value(const ast::Name& n) { names_.push_back(n); }
  void quantity(const ast::Quantity& q) { quantities_.push_back(q); }
  void param(const ast::Name& n, const ast::Name& kind) { params_.push_back({n, kind}); }
  void attribute(const ast::Name& name, const ast::Name& initial, bool reasonability);
  void color(const ast::Name& name, const ast::Name& keyword, const ast::Quantity& angle);
  void trsf(const ast::Name& name, Loc loc);
  void beginDevice(const ast::Name& name);
  void endDevice(Loc endLoc);
  // A header with a syntax error still opens its block, so that the body is checked for syntax
  // and the rest of the file parses; such a function is declared but not compiled.
  void beginFunction(const ast::Name& name, bool headerBroken = false);
  void endFunction(Loc endLoc);
  // The device or function block being parsed, for the lexer to close one left open. A block
  // whose header had no name (`function (x)`) has a name with empty text at its keyword.
  bool inBlock() const { return block_ != Block::None; }
  const char* openBlockKind() const { return block_ == Block::Device ? "device" : "function"; }
  const ast::Name& openBlockName() const { return block_ == Block::Device ? device_.name : function_.name; }

  // Statements: the arguments parsed since the last one ended belong to this one.
  void statement(const ast::Name& command);    // a line of the open device or function block
  void restriction(const ast::Name& target);   // `restrict F REQUIRES ... CHANGES ...`
  void abandonStatement();  // error recovery: drop what the broken line had started

  // Arguments
  void argQuantity(const ast::Quantity& q);
  void argProduct(Loc loc);
  void argName(const ast::Name& name);  // a bare name
  void argAssign(const ast::Name& key, const ast::Name& value, Loc loc);
  void argAssignQuantity(const ast::Name& key, const ast::Quantity& value, Loc loc);
  void argCompare(ast::CmpOp op, Loc loc);
  void argString(std::string_view text, Loc loc);
  void clauseItem(const ast::Name& key, const ast::Quantity& value);
  void argClause(std::string_view head, Loc loc);

  // Position equations: factors gather until argProduct; inv(...) reverses and inverts its range.
  void factor(const ast::Name& name, const ast::Name& member = {});
  void beginInv() { invStarts_.push_back(out_.factors.size()); }
  void endInv();

  // Called once after parsing: points every view into the finished arrays (re-points what an
  // array's reallocation left behind).
  void finish();

 private:
  enum class Block { None, Device, Function };
  ast::Statement take(const ast::Name& command);
  ast::Arg& newArg(ast::ArgType type, Loc loc);

  ast::File& out_;
  std::vector<ast::Name> names_;
  std::vector<ast::Quantity> quantities_;
  std::vector<ast::Param> params_;
  std::vector<std::size_t> invStarts_;
  // Where the current statement's arguments, product's factors and clause's items start.
  std::size_t argStart_ = 0, factorStart_ = 0, assignStart_ = 0;
  struct Moved {
    bool args = false, factors = false, assigns = false;
  } moved_;  // which of the file's arrays reallocated since parsing began
  Block block_ = Block::None;
  ast::DeviceDecl device_;
  ast::FunctionDecl function_;
};

}  // namespace labseq::lang
