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
  device_ = ast::DeviceDecl{name, {}, {}};
  block_ = target_ = Target::Device;
}

void AstBuilder::endDevice(Loc endLoc) {
  device_.endLoc = endLoc;
  out_.devices.push_back(std::move(device_));
  device_ = {};
  block_ = target_ = Target::None;
}

void AstBuilder::beginFunction(const ast::Name& name) {
  function_ = ast::FunctionDecl{name, params_, {}, {}};
  block_ = target_ = Target::Function;
}

void AstBuilder::endFunction(Loc endLoc) {
  function_.endLoc = endLoc;
  out_.functions.push_back(std::move(function_));
  function_ = {};
  block_ = target_ = Target::None;
}

std::vector<ast::Statement>* AstBuilder::container() {
  switch (target_) {
    case Target::Device: return &device_.lines;
    case Target::Function: return &function_.body;
    case Target::Restrict: return &out_.restrictions;
    case Target::None: return nullptr;
  }
  return nullptr;
}

void AstBuilder::beginStatement(const ast::Name& command, Loc loc) {
  current_ = ast::Statement{command, {}, loc, static_cast<uint32_t>(out_.args.size()), 0};
  inStatement_ = true;
}

void AstBuilder::endStatement() {
  current_.argCount = static_cast<uint32_t>(out_.args.size()) - current_.firstArg;
  if (auto* c = container()) c->push_back(current_);
  inStatement_ = false;
  if (target_ == Target::Restrict) target_ = block_;
}

void AstBuilder::abandonStatement() {
  // Arguments already appended stay in the arrays unreferenced: harmless, and cheaper than erasing.
  pending_.clear();
  invStarts_.clear();
  inStatement_ = false;
  if (target_ == Target::Restrict) target_ = block_;
}

void AstBuilder::argQuantity(const ast::Quantity& q, Loc loc) {
  ast::Arg a;
  a.type = ast::ArgType::Quantity;
  a.loc = loc;
  a.qty = q;
  out_.args.push_back(a);
}

void AstBuilder::argProduct(Loc loc) {
  ast::Arg a;
  a.type = ast::ArgType::Product;
  a.loc = loc;
  a.first = static_cast<uint32_t>(out_.factors.size());
  a.count = static_cast<uint32_t>(pending_.size());
  out_.factors.insert(out_.factors.end(), pending_.begin(), pending_.end());
  pending_.clear();
  invStarts_.clear();
  out_.args.push_back(a);
}

void AstBuilder::argAssign(const ast::Name& key, const ast::Name& value, Loc loc) {
  ast::Arg a;
  a.type = ast::ArgType::Assign;
  a.loc = loc;
  a.assign.key = key;
  a.assign.valueName = value;
  out_.args.push_back(a);
}

void AstBuilder::argAssignQuantity(const ast::Name& key, const ast::Quantity& value, Loc loc) {
  ast::Arg a;
  a.type = ast::ArgType::Assign;
  a.loc = loc;
  a.assign.key = key;
  a.assign.valueQty = value;
  a.assign.isQuantity = true;
  out_.args.push_back(a);
}

void AstBuilder::argCompare(ast::CmpOp op, Loc loc) {
  ast::Arg a;
  a.type = ast::ArgType::Compare;
  a.loc = loc;
  a.cmp = op;
  out_.args.push_back(a);
}

void AstBuilder::argString(std::string_view text, Loc loc) {
  ast::Arg a;
  a.type = ast::ArgType::String;
  a.loc = loc;
  a.text = text;
  out_.args.push_back(a);
}

void AstBuilder::clauseItem(const ast::Name& key, const ast::Quantity& value) {
  ast::Assign item;
  item.key = key;
  item.valueQty = value;
  item.isQuantity = true;
  out_.clauseItems.push_back(item);
}

void AstBuilder::argClause(Loc loc) {
  ast::Arg a;
  a.type = ast::ArgType::Clause;
  a.loc = loc;
  a.clauseHead = clauseHead_;
  a.first = static_cast<uint32_t>(clauseStart_);
  a.count = static_cast<uint32_t>(out_.clauseItems.size() - clauseStart_);
  out_.args.push_back(a);
}

void AstBuilder::factor(const ast::Name& name, const ast::Name& member) { pending_.push_back(ast::Factor{name, member, false}); }

void AstBuilder::endInv() {
  if (invStarts_.empty()) return;
  std::size_t start = invStarts_.back();
  invStarts_.pop_back();
  // inv(a * b) = inv(b) * inv(a)
  std::reverse(pending_.begin() + static_cast<long>(start), pending_.end());
  for (std::size_t i = start; i < pending_.size(); ++i) pending_[i].inverse = !pending_[i].inverse;
}

void AstBuilder::finish() {
  for (auto& a : out_.args) {
    if (a.type == ast::ArgType::Product) a.factors = {out_.factors.data() + a.first, a.count};
    if (a.type == ast::ArgType::Clause) a.clauseItems = {out_.clauseItems.data() + a.first, a.count};
  }
  auto fix = [&](std::vector<ast::Statement>& list) {
    for (auto& s : list) s.args = {out_.args.data() + s.firstArg, s.argCount};
  };
  for (auto& d : out_.devices) fix(d.lines);
  for (auto& f : out_.functions) fix(f.body);
  fix(out_.restrictions);
}

}  // namespace labseq::lang
