#pragma once
// The commands of Table I (plus wait, message, fail, readbarcode) as builtins over a Robot.
#include "builtins/robot.hpp"
#include "runtime/vm/builtin.hpp"

namespace labseq::builtins {

// Registers every standard command bound to `robot` (which may be null for lint and disasm: the
// signatures are what the checker needs; invoking with a null robot fails cleanly).
void registerStandard(vm::BuiltinTable& table, Robot* robot);
// Device-block keys the lab's engines read (besides station, base, frame).
void registerDeviceKeys(vm::BuiltinTable& table);

}  // namespace labseq::builtins
