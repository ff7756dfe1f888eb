# Tests and the crash-test child for the state machine and its journal (runtime/state).
add_executable(labseq_state_crash_child crash_child.cpp)
target_link_libraries(labseq_state_crash_child PRIVATE labseq_state)
labseq_target_defaults(labseq_state_crash_child)

labseq_add_test(labseq_test_state
  SOURCES schema_test.cpp state_machine_test.cpp journal_test.cpp crash_test.cpp identity_test.cpp fault_test.cpp
          write_behind_test.cpp
          failing_vfs.cpp raw_journal.cpp
  LIBS labseq_state SQLite::SQLite3)
add_dependencies(labseq_test_state labseq_state_crash_child)
target_compile_definitions(labseq_test_state PRIVATE
  LABSEQ_CRASH_CHILD="$<TARGET_FILE:labseq_state_crash_child>"
  LABSEQ_STATE_TEST_TMP="${CMAKE_BINARY_DIR}/tmp")

labseq_add_bench(bench_journal SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_journal.cpp LIBS labseq_state)
if(TARGET bench_journal)
  target_compile_definitions(bench_journal PRIVATE LABSEQ_BENCH_TMP="${CMAKE_BINARY_DIR}/tmp/bench")
endif()

# 1,000 SIGKILLs at random points of SampleManagement (test/bench/bench_journal_crash.cpp).
labseq_add_bench(bench_journal_crash SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_journal_crash.cpp raw_journal.cpp
  LIBS labseq_state SQLite::SQLite3)
if(TARGET bench_journal_crash)
  target_compile_definitions(bench_journal_crash PRIVATE LABSEQ_BENCH_TMP="${CMAKE_BINARY_DIR}/tmp/bench")
endif()
