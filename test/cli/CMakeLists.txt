# The labseq program's huge-page heap, in a process of its own.
labseq_add_test(labseq_test_heap SOURCES test_huge_heap.cpp ${CMAKE_SOURCE_DIR}/cli/huge_heap.cpp)

# labseq state / journal / serve on the journal, as processes (cli/cmd_state.cpp).
if(TARGET labseq)
  labseq_add_test(labseq_test_state_cli SOURCES test_state_cli.cpp LIBS labseq_state SQLite::SQLite3)
  add_dependencies(labseq_test_state_cli labseq)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/tmp/cli)
  target_compile_definitions(labseq_test_state_cli PRIVATE LABSEQ_BIN="$<TARGET_FILE:labseq>"
                                                         LABSEQ_CLI_TEST_TMP="${CMAKE_BINARY_DIR}/tmp/cli")
endif()
