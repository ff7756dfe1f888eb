#pragma once
// Checks one function against the declarations and the builtins' signatures and lowers it to
// bytecode: names, arity, kinds, units, checkstate, newtrsf scoping, pushspeed/popspeed balance.
#include <memory>

#include "lang/declarations.hpp"

namespace labseq::lang {

// Returns the compiled function, or nullptr if it had errors (all of them reported).
std::shared_ptr<vm::Function> compileFunction(const FunctionSignature& sig, const Declarations& decls,
                                              const vm::Program& program, const vm::BuiltinTable& builtins, Diagnostics& diags);

// No recursion: reports every cycle of the call graph (function index -> callees) once, naming
// its functions in order.
void checkCallGraph(const Declarations& decls, const std::vector<std::vector<uint32_t>>& graph, Diagnostics& diags);

}  // namespace labseq::lang
