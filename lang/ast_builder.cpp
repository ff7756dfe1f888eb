#include "lang/ast_builder.hpp"

#include <algorithm>

namespace labseq::lang {

void AstBuilder::attribute(const ast::Name& name, const ast::Name& initial, bool reasonability) {
  out_.attributes.push_back({name, names_, initial, reasonability});
}

void AstBuilder::color(const ast::Name& name, const ast::Name& keyword, const ast::Quantity& angle) {
  out_.colors.push_back({name, keyword, angle});
}

void AstBuilder::trsf(const ast::Name& name, Loc loc) { out_.trsfs.push_back({name, quantities_, loc}); }

void AstBuilder::beginDevice(const ast::Name& name) {
  device_ = ast::DeviceDecl{name, {}, {}, static_cast<uint32_t>(out_.statements.size()), 0};
  block_ = Block::Device;
}

void AstBuilder::endDevice(Loc endLoc) {
  device_.endLoc = endLoc;
  device_.lineCount = static_cast<uint32_t>(out_.statements.size()) - device_.firstLine;
  out_.devices.push_back(std::move(device_));
  device_ = {};
  block_ = Block::None;
}

void AstBuilder::beginFunction(const ast::Name& name) {
  function_ = ast::FunctionDecl{name, params_, {}, {}, static_cast<uint32_t>(out_.statements.size()), 0};
  block_ = Block::Function;
}

void AstBuilder::endFunction(Loc endLoc) {
  function_.endLoc = endLoc;
  function_.statementCount = static_cast<uint32_t>(out_.statements.size()) - function_.firstStatement;
  out_.functions.push_back(std::move(function_));
  function_ = {};
  block_ = Block::None;
}

ast::Statement AstBuilder::take(const ast::Name& command) {
  ast::Statement s{command, {}, static_cast<uint32_t>(argStart_), static_cast<uint32_t>(out_.args.size() - argStart_)};
  argStart_ = out_.args.size();
  return s;
}

void AstBuilder::statement(const ast::Name& command) {
  ast::Statement s = take(command);
  if (block_ != Block::None) out_.statements.push_back(s);
}

void AstBuilder::restriction(const ast::Name& target) { out_.restrictions.push_back(take(target)); }

void AstBuilder::abandonStatement() {
  // What the broken line appended stays in the arrays unreferenced: harmless, and cheaper than erasing.
  invStarts_.clear();
  argStart_ = out_.args.size();
  factorStart_ = out_.factors.size();
  assignStart_ = out_.assigns.size();
}

ast::Arg& AstBuilder::newArg(ast::ArgType type, Loc loc) {
  ast::Arg& a = out_.args.emplace_back();
  a.type = type;
  a.loc = loc;
  return a;
}

void AstBuilder::argQuantity(const ast::Quantity& q) {
  ast::Arg& a = newArg(ast::ArgType::Quantity, q.loc);
  a.number = q.value;
  a.dim = q.dim;
  a.plainZero = q.plainZero;
}

void AstBuilder::argProduct(Loc loc) {
  ast::Arg& a = newArg(ast::ArgType::Product, loc);
  a.first = static_cast<uint32_t>(factorStart_);
  a.count = static_cast<uint32_t>(out_.factors.size() - factorStart_);
  factorStart_ = out_.factors.size();
  invStarts_.clear();
}

void AstBuilder::argName(const ast::Name& name) { newArg(ast::ArgType::Name, name.loc).text = name.text; }

void AstBuilder::argAssign(const ast::Name& key, const ast::Name& value, Loc loc) {
  ast::Arg& a = newArg(ast::ArgType::Assign, loc);
  a.first = static_cast<uint32_t>(out_.assigns.size());
  a.count = 1;
  ast::Assign& item = out_.assigns.emplace_back();
  item.key = key;
  item.valueName = value;
  assignStart_ = out_.assigns.size();
}

void AstBuilder::argAssignQuantity(const ast::Name& key, const ast::Quantity& value, Loc loc) {
  ast::Arg& a = newArg(ast::ArgType::Assign, loc);
  a.first = static_cast<uint32_t>(out_.assigns.size());
  a.count = 1;
  ast::Assign& item = out_.assigns.emplace_back();
  item.key = key;
  item.valueQty = value;
  item.isQuantity = true;
  assignStart_ = out_.assigns.size();
}

void AstBuilder::argCompare(ast::CmpOp op, Loc loc) { newArg(ast::ArgType::Compare, loc).cmp = op; }

void AstBuilder::argString(std::string_view text, Loc loc) { newArg(ast::ArgType::String, loc).text = text; }

void AstBuilder::clauseItem(const ast::Name& key, const ast::Quantity& value) {
  ast::Assign& item = out_.assigns.emplace_back();
  item.key = key;
  item.valueQty = value;
  item.isQuantity = true;
}

void AstBuilder::argClause(std::string_view head, Loc loc) {
  ast::Arg& a = newArg(ast::ArgType::Clause, loc);
  a.text = head;
  a.first = static_cast<uint32_t>(assignStart_);
  a.count = static_cast<uint32_t>(out_.assigns.size() - assignStart_);
  assignStart_ = out_.assigns.size();
}

void AstBuilder::factor(const ast::Name& name, const ast::Name& member) { out_.factors.push_back(ast::Factor{name, member, false}); }

void AstBuilder::endInv() {
  if (invStarts_.empty()) return;
  auto start = out_.factors.begin() + static_cast<long>(invStarts_.back());
  invStarts_.pop_back();
  // inv(a * b) = inv(b) * inv(a)
  std::reverse(start, out_.factors.end());
  for (auto it = start; it != out_.factors.end(); ++it) it->inverse = !it->inverse;
}

void AstBuilder::finish() {
  for (auto& a : out_.args) {
    if (a.type == ast::ArgType::Product) a.factorData = out_.factors.data() + a.first;
    if (a.type == ast::ArgType::Assign || a.type == ast::ArgType::Clause) a.assignData = out_.assigns.data() + a.first;
  }
  auto fix = [&](std::vector<ast::Statement>& list) {
    for (auto& s : list) s.args = {out_.args.data() + s.firstArg, s.argCount};
  };
  fix(out_.statements);
  fix(out_.restrictions);
  for (auto& d : out_.devices) d.lines = {out_.statements.data() + d.firstLine, d.lineCount};
  for (auto& f : out_.functions) f.body = {out_.statements.data() + f.firstStatement, f.statementCount};
}

}  // namespace labseq::lang
