#pragma once
// What the parser's actions call: builds an ast::File into flat arrays as tokens arrive, so the
// parser's semantic values stay small (names and quantities) and nothing is moved twice.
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
  void beginFunction(const ast::Name& name);
  void endFunction(Loc endLoc);
  void beginRestrict() { target_ = Target::Restrict; }

  // Statements
  void beginStatement(const ast::Name& command, Loc loc);
  void endStatement();
  void abandonStatement();  // error recovery: drop what the broken line had started

  // Arguments
  void argQuantity(const ast::Quantity& q, Loc loc);
  void argProduct(Loc loc);
  void argAssign(const ast::Name& key, const ast::Name& value, Loc loc);
  void argAssignQuantity(const ast::Name& key, const ast::Quantity& value, Loc loc);
  void argCompare(ast::CmpOp op, Loc loc);
  void argString(std::string_view text, Loc loc);
  void beginClause(const ast::Name& head) { clauseHead_ = head; clauseStart_ = out_.clauseItems.size(); }
  void clauseItem(const ast::Name& key, const ast::Quantity& value);
  void argClause(Loc loc);

  // Position equations: factors gather until argProduct; inv(...) reverses and inverts its range.
  void factor(const ast::Name& name, const ast::Name& member = {});
  void beginInv() { invStarts_.push_back(pending_.size()); }
  void endInv();

  // Called once after parsing: points every span into the finished arrays.
  void finish();

 private:
  enum class Target { None, Device, Function, Restrict };
  std::vector<ast::Statement>* container();

  ast::File& out_;
  std::vector<ast::Name> names_;
  std::vector<ast::Quantity> quantities_;
  std::vector<ast::Param> params_;
  std::vector<ast::Factor> pending_;
  std::vector<std::size_t> invStarts_;
  ast::Name clauseHead_;
  std::size_t clauseStart_ = 0;
  ast::Statement current_;
  bool inStatement_ = false;
  Target target_ = Target::None, block_ = Target::None;
  ast::DeviceDecl device_;
  ast::FunctionDecl function_;
};

}  // namespace labseq::lang
