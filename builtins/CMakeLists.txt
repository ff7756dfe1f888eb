# The script commands of Table I: thin bindings from the VM to a Robot (builtins/robot.hpp).
labseq_add_library(labseq_builtins STATIC standard.cpp)
target_link_libraries(labseq_builtins PUBLIC labseq_vm)
