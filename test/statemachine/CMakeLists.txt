# The state machine end to end: the Table II sequence and its mutations, statically and at run time.
labseq_add_test(labseq_test_statemachine SOURCES table2.cpp test_sequences.cpp test_restrict.cpp
  LIBS labseq_runtime labseq_builtins)
labseq_add_bench(bench_statecheck SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_statecheck.cpp table2.cpp
  LIBS labseq_runtime labseq_builtins)
if(TARGET bench_statecheck)
  target_include_directories(bench_statecheck PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
