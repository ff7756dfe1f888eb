// The whole check of one file without touching the disk, in the order Database::refresh() runs
// it: parse, Declarations::build, compileFunction for every function, checkCallGraph. A clean
// result is then loaded into a VM and every function without parameters is invoked (the standard
// builtins without a robot refuse cleanly, so this runs calls, callif, transforms and checkstate).
#include <sstream>

#include "builtins/standard.hpp"
#include "lang/compiler.hpp"
#include "lang/declarations.hpp"
#include "lang/parse.hpp"
#include "runtime/vm/vm.hpp"
#include "test/fuzz/fuzz_common.hpp"

using namespace labseq;

namespace {

const vm::BuiltinTable& table() {
  static const vm::BuiltinTable t = [] {
    vm::BuiltinTable b;
    builtins::registerStandard(b, nullptr);
    return b;
  }();
  return t;
}

class Host : public vm::Host {
 public:
  Eigen::Isometry3d deviceFrame(uint32_t) override { return Eigen::Isometry3d::Identity(); }
};

class Gate : public vm::StateGate {
 public:
  bool require(uint32_t, const vm::Rule&, vm::ErrorText&) override { return true; }
  void complete(uint32_t, const vm::Rule&) override {}
  void interrupted(uint32_t, const vm::Rule&, std::string_view) override {}
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  lang::SourceFile src = fuzz::sourceFrom(data, size);
  lang::Diagnostics diags;
  lang::ast::File tree = lang::parseFile(src, 0, diags);
  lang::Declarations decls;
  std::vector<lang::ParsedFile> files{{&src, 0, &tree}};
  decls.build(files, table(), diags);
  vm::Program& prog = decls.program();
  bool allCompiled = true;
  for (const auto& sig : decls.functions()) {
    lang::Diagnostics d;
    auto fn = lang::compileFunction(sig, decls, prog, table(), d);
    if (!fn) allCompiled = false;
    // A refusal always says why: here, or in the declarations (a bad parameter kind).
    if (!fn && !d.hasErrors() && !diags.hasErrors()) __builtin_trap();
    diags.append(d);
    prog.functions.push_back(std::move(fn));
  }
  lang::checkCallGraph(decls, decls.callGraph(), diags);
  lang::SourceSet set;
  set.add(&src);
  std::ostringstream out;
  if (diags.all().size() <= 64) lang::printDiagnostics(out, set, diags, lang::DiagnosticFormat::Json);

  if (!allCompiled || diags.hasErrors()) return 0;
  auto program = std::make_shared<vm::Program>(prog);
  Host host;
  Gate gate;
  vm::Vm machine(table(), host, &gate, vm::Limits{32, 100000});
  vm::ErrorText why;
  if (!machine.load(program, why)) __builtin_trap();
  for (uint32_t i = 0; i < program->functions.size(); ++i) {
    if (!program->functions[i]->params.empty()) continue;
    if (!machine.invoke(i, {})) __builtin_trap();
    vm::RunState s = machine.run();
    if (s == vm::RunState::Suspended || s == vm::RunState::Ready) __builtin_trap();
  }
  return 0;
}
