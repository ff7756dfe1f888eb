# runtime/vm: the VM (labseq_vm). runtime/state: the live state machine and its journal
# (labseq_state). Here: the host (labseq_runtime): the script database, the journaled state gate and
# the embedding API. runtime/control: the runtime loop and the control lock below every transport
# (labseq_control). runtime/server: the JSON-RPC server (labseq_server). runtime/sila: the SiLA 2
# server (labseq_sila).
add_subdirectory(vm)
add_subdirectory(state)

labseq_add_library(labseq_runtime STATIC database.cpp tree_watch.cpp journaled_gate.cpp guarded_robot.cpp closest_name.cpp arguments.cpp labseq.cpp)
target_link_libraries(labseq_runtime PUBLIC labseq_common labseq_vm labseq_lang labseq_state labseq_builtins)

add_subdirectory(control)
add_subdirectory(server)
add_subdirectory(sila/discovery)
add_subdirectory(sila)
