#pragma once
// The database-wide namespace: every top-level declaration of every file, resolved into the
// Program's tables (attributes, colors, transforms, devices) and the functions' signatures.
#include <optional>
#include <string_view>
#include <vector>

#include "lang/ast.hpp"
#include "lang/diagnostics.hpp"
#include "runtime/vm/builtin.hpp"
#include "runtime/vm/bytecode.hpp"

namespace labseq::lang {

enum class SymbolKind : uint8_t { Attribute, Color, Trsf, Device, Function };
const char* symbolKindName(SymbolKind k);

struct Symbol {
  SymbolKind kind;
  uint32_t index;  // into the Program table of that kind (functions: Declarations::functions)
  Loc loc;
  // Defined more than once (E-duplicate): the name means the oldest definition, and what a use
  // finds wrong with it is not reported again (it may have meant the other one).
  bool duplicated = false;
};

struct FunctionSignature {
  const ast::FunctionDecl* decl;
  uint32_t index;
  uint32_t fileIndex;
  std::string file;
  std::vector<vm::ParamInfo> params;
  bool paramsOk = true;
};

struct ParsedFile {
  const SourceFile* source;
  uint32_t fileIndex;
  const ast::File* tree;
};

class Declarations {
 public:
  // Collects the declarations of all files; duplicates and bad declarations become diagnostics.
  void build(const std::vector<ParsedFile>& files, const vm::BuiltinTable& builtins, Diagnostics& diags);

  const Symbol* find(std::string_view name) const;
  vm::Program& program() { return program_; }
  const vm::Program& program() const { return program_; }
  const std::vector<FunctionSignature>& functions() const { return functions_; }
  // Who calls whom, read from the call/callif statements (so it exists even for functions that
  // failed to compile): the basis of the recursion check.
  std::vector<std::vector<uint32_t>> callGraph() const;
  std::vector<uint32_t> calleesOf(uint32_t function) const;  // one function's row of it
  // The `restrict F REQUIRES ... CHANGES ...` declarations that tighten function F's rule.
  const std::vector<const ast::Statement*>& restrictionsOf(uint32_t function) const { return restrictions_[function]; }
  // After an edit that left a file's declarations as they were (same declarationFingerprint):
  // points the declarations at the file's new tree, so that only its functions need recompiling.
  // The file's old source must still be alive during the call.
  void rebind(const std::vector<ParsedFile>& files, uint32_t fileIndex, const ast::File& tree);

 private:
  // Enters a definition whose table has `tableSize` entries. Returns the slot it takes: the table's
  // end, or the slot of a same-kind definition it replaces, or nothing (a newer duplicate: dropped).
  std::optional<uint32_t> define(std::string_view name, SymbolKind kind, uint32_t tableSize, Loc loc, Diagnostics& diags);
  // Is the definition at `a` newer than the one at `b` (by file modification time, then place)?
  bool newer(const Loc& a, const Loc& b) const;
  template <class T>
  static void put(std::vector<T>& table, uint32_t slot, T value) {
    if (slot == table.size()) table.push_back(std::move(value));
    else table[slot] = std::move(value);
  }
  void addAttribute(const ast::AttributeDecl& d, Diagnostics& diags);
  void addColor(const ast::ColorDecl& d, Diagnostics& diags);
  void addTrsf(const ast::TrsfDecl& d, Diagnostics& diags);
  void addDevice(const ast::DeviceDecl& d, const SourceFile& src, const vm::BuiltinTable& builtins, Diagnostics& diags);
  void addFunction(const ast::FunctionDecl& d, uint32_t fileIndex, const std::string& file, Diagnostics& diags);
  void collectRestrictions(const std::vector<ParsedFile>& files, Diagnostics* diags);

  vm::NameMap<std::string_view, Symbol> symbols_;  // keys view the declaring file's text
  std::vector<int64_t> modified_;                   // by file index, for newer()
  std::vector<FunctionSignature> functions_;
  std::vector<std::vector<const ast::Statement*>> restrictions_;
  vm::Program program_;
};

// Shared by declarations and the compiler.
bool quantityFits(const ast::Quantity& q, Dimension want);
std::string quantityMismatch(const ast::Quantity& q, Dimension want, std::string_view what);
// Six quantities x y z rx ry rz (fixed axes: R = Rz * Ry * Rx); false with a diagnostic if they don't fit.
bool coordspecToIsometry(std::span<const ast::Quantity> q, Loc where, Eigen::Isometry3d& out, Diagnostics& diags);
std::string withArticle(std::string_view noun);
// " (did you mean 'x'?)" for the candidate nearest to `name` in edit distance, if one is near.
std::string suggest(std::string_view name, const std::vector<std::string>& candidates);
// A hash of everything a file declares (names, kinds, values, device data, signatures,
// restrictions) and nothing of its function bodies.
uint64_t declarationFingerprint(const ast::File& file);
bool paramKindFromName(std::string_view name, vm::ArgKind& kind);

}  // namespace labseq::lang
