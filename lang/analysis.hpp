#pragma once
// An analysis the script database runs after compiling, one function at a time, so that an edit
// re-analyzes only the functions it can affect. The state-machine checker is one.
#include <cstdint>
#include <vector>

#include "lang/declarations.hpp"
#include "lang/diagnostics.hpp"
#include "runtime/vm/bytecode.hpp"

namespace labseq::lang {

class Analysis {
 public:
  virtual ~Analysis() = default;
  // Once per refresh, before analyze(); all three stay valid until the next prepare(). callGraph:
  // each function's callees, from its code, or from its call statements if it did not compile
  // (the database keeps it, so an analysis need not read every function to know who is called).
  virtual void prepare(const vm::Program& program, const Declarations& decls, const std::vector<std::vector<uint32_t>>& callGraph) = 0;
  virtual void analyze(uint32_t function, Diagnostics& diags) = 0;
};

}  // namespace labseq::lang
