#pragma once
// Host-side arguments of an invocation ("pipette", "35mm") turned into VM values, checked against
// the function's parameter kinds with the same unit rules as a script.
#include <string>
#include <vector>

#include "runtime/vm/vm.hpp"

namespace labseq {

// False with `error` set (naming the parameter) if an argument does not fit.
bool parseArguments(const vm::Program& program, const vm::Function& fn, const std::vector<std::string>& args,
                    std::vector<vm::Value>& out, std::string& error);

}  // namespace labseq
