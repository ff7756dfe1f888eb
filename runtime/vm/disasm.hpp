#pragma once
#include <iosfwd>

#include "runtime/vm/bytecode.hpp"

namespace labseq::vm {

// Prints a function's bytecode with its operands decoded, one instruction a line.
void disassemble(std::ostream& out, const Program& program, const Function& fn);

}  // namespace labseq::vm
