labseq_add_test(labseq_test_lab SOURCES test_lab.cpp LIBS labseq_lab labseq_runtime)

# cli/cmd_dryrun.cpp in a stand-alone driver until it is part of the labseq program.
add_executable(labseq_dryrun_driver dryrun_main.cpp ${CMAKE_SOURCE_DIR}/cli/cmd_dryrun.cpp ${CMAKE_SOURCE_DIR}/cli/cmd_lint.cpp
  ${CMAKE_SOURCE_DIR}/cli/lint_support.cpp)
target_link_libraries(labseq_dryrun_driver PRIVATE labseq_lab labseq_runtime labseq_builtins CLI11::CLI11)
labseq_target_defaults(labseq_dryrun_driver)
set_target_properties(labseq_dryrun_driver PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

labseq_add_bench(bench_lab SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_lab.cpp LIBS labseq_lab labseq_runtime)
