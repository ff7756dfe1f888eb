#include "lang/ast_builder.hpp"

#include <algorithm>

namespace labseq::lang {

namespace {

// Appends to one of the file's arrays, noting when it had to move (then finish() re-points what
// views into it; the reserve in parseFile makes that rare).
template <class T>
T& append(std::vector<T>& v, bool& moved) {
  if (v.size() == v.capacity()) moved = true;
  return v.emplace_back();
}

}  // namespace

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
  if (!device_.name.text.empty()) out_.devices.push_back(std::move(device_));  // a nameless one: only its syntax is checked
  device_ = {};
  block_ = Block::None;
}

void AstBuilder::beginFunction(const ast::Name& name, bool headerBroken) {
  function_ = ast::FunctionDecl{name, params_, {}, {}, static_cast<uint32_t>(out_.statements.size()), 0, headerBroken};
  block_ = Block::Function;
}

void AstBuilder::endFunction(Loc endLoc) {
  function_.endLoc = endLoc;
  function_.statementCount = static_cast<uint32_t>(out_.statements.size()) - function_.firstStatement;
  if (!function_.name.text.empty()) out_.functions.push_back(std::move(function_));
  function_ = {};
  block_ = Block::None;
}

ast::Statement AstBuilder::take(const ast::Name& command) {
  auto count = static_cast<uint32_t>(out_.args.size() - argStart_);
  ast::Statement s{command, {out_.args.data() + argStart_, count}, static_cast<uint32_t>(argStart_), count};
  argStart_ = out_.args.size();
  return s;
}

void AstBuilder::statement(const ast::Name& command) {
  ast::Statement s = take(command);
  if (block_ != Block::None) out_.statements.push_back(s);  // blocks view them in finish()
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
  ast::Arg& a = append(out_.args, moved_.args);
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
  a.factorData = out_.factors.data() + factorStart_;
  factorStart_ = out_.factors.size();
  invStarts_.clear();
}

void AstBuilder::argName(const ast::Name& name) { newArg(ast::ArgType::Name, name.loc).text = name.text; }

void AstBuilder::argAssign(const ast::Name& key, const ast::Name& value, Loc loc) {
  ast::Arg& a = newArg(ast::ArgType::Assign, loc);
  a.first = static_cast<uint32_t>(out_.assigns.size());
  a.count = 1;
  ast::Assign& item = append(out_.assigns, moved_.assigns);
  a.assignData = &item;
  item.key = key;
  item.valueName = value;
  assignStart_ = out_.assigns.size();
}

void AstBuilder::argAssignQuantity(const ast::Name& key, const ast::Quantity& value, Loc loc) {
  ast::Arg& a = newArg(ast::ArgType::Assign, loc);
  a.first = static_cast<uint32_t>(out_.assigns.size());
  a.count = 1;
  ast::Assign& item = append(out_.assigns, moved_.assigns);
  a.assignData = &item;
  item.key = key;
  item.valueQty = value;
  item.isQuantity = true;
  assignStart_ = out_.assigns.size();
}

void AstBuilder::argCompare(ast::CmpOp op, Loc loc) { newArg(ast::ArgType::Compare, loc).cmp = op; }

void AstBuilder::argString(std::string_view text, Loc loc) { newArg(ast::ArgType::String, loc).text = text; }

void AstBuilder::clauseItem(const ast::Name& key, const ast::Quantity& value) {
  ast::Assign& item = append(out_.assigns, moved_.assigns);
  item.key = key;
  item.valueQty = value;
  item.isQuantity = true;
}

void AstBuilder::argClause(std::string_view head, Loc loc) {
  ast::Arg& a = newArg(ast::ArgType::Clause, loc);
  a.text = head;
  a.first = static_cast<uint32_t>(assignStart_);
  a.count = static_cast<uint32_t>(out_.assigns.size() - assignStart_);
  a.assignData = out_.assigns.data() + assignStart_;
  assignStart_ = out_.assigns.size();
}

void AstBuilder::factor(const ast::Name& name, const ast::Name& member) { append(out_.factors, moved_.factors) = ast::Factor{name, member, false}; }

void AstBuilder::endInv() {
  if (invStarts_.empty()) return;
  auto start = out_.factors.begin() + static_cast<long>(invStarts_.back());
  invStarts_.pop_back();
  // inv(a * b) = inv(b) * inv(a)
  std::reverse(start, out_.factors.end());
  for (auto it = start; it != out_.factors.end(); ++it) it->inverse = !it->inverse;
}

void AstBuilder::finish() {
  if (moved_.factors || moved_.assigns)
    for (auto& a : out_.args) {
      if (a.type == ast::ArgType::Product) a.factorData = out_.factors.data() + a.first;
      if (a.type == ast::ArgType::Assign || a.type == ast::ArgType::Clause) a.assignData = out_.assigns.data() + a.first;
    }
  if (moved_.args) {
    for (auto& s : out_.statements) s.args = {out_.args.data() + s.firstArg, s.argCount};
    for (auto& s : out_.restrictions) s.args = {out_.args.data() + s.firstArg, s.argCount};
  }
  for (auto& d : out_.devices) d.lines = {out_.statements.data() + d.firstLine, d.lineCount};
  for (auto& f : out_.functions) f.body = {out_.statements.data() + f.firstStatement, f.statementCount};
}

}  // namespace labseq::lang
