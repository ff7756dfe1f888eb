# labseq_vm: bytecode, builtin ABI and the VM, with no dependency on the compiler (a host can ship
# the VM alone). labseq_runtime: the script database, state machine and embedding API.
add_library(labseq_vm STATIC bytecode.cpp builtin.cpp vm.cpp disasm.cpp)
target_include_directories(labseq_vm PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:include/labseq>)
target_link_libraries(labseq_vm PUBLIC Eigen3::Eigen)
labseq_target_defaults(labseq_vm)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/state/CMakeLists.txt)
  add_subdirectory(state)
endif()

add_library(labseq_runtime STATIC database.cpp tree_watch.cpp journaled_gate.cpp arguments.cpp labseq.cpp)
target_link_libraries(labseq_runtime PUBLIC labseq_vm labseq_lang labseq_state)
labseq_target_defaults(labseq_runtime)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()
