#pragma once
// An analysis the script database runs after compiling, one function at a time, so that an edit
// re-analyzes only the functions it can affect. The state-machine checker is one.
#include <cstdint>

#include "lang/declarations.hpp"
#include "lang/diagnostics.hpp"
#include "runtime/vm/bytecode.hpp"

namespace labseq::lang {

class Analysis {
 public:
  virtual ~Analysis() = default;
  // Once per refresh, before analyze(); both stay valid until the next prepare().
  virtual void prepare(const vm::Program& program, const Declarations& decls) = 0;
  virtual void analyze(uint32_t function, Diagnostics& diags) = 0;
};

}  // namespace labseq::lang
