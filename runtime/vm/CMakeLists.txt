# labseq_vm: bytecode, builtin ABI, signatures and the VM, with no dependency on the compiler: a
# host can ship the VM alone (docs/bytecode.md).
labseq_add_library(labseq_vm STATIC bytecode.cpp builtin.cpp vm.cpp disasm.cpp)
target_link_libraries(labseq_vm PUBLIC labseq_common Eigen3::Eigen)
