# Front end: every check of the language contract with its exact diagnostic, hostile input,
# the three output formats; the state-machine checker end to end (the Table II sequence and its
# mutations, statically and at run time).
labseq_add_test(labseq_test_lang SOURCES
  test_syntax.cpp
  test_numbers.cpp
  test_names.cpp
  test_arguments.cpp
  test_structure.cpp
  test_formats.cpp
  test_hostile.cpp
  test_doc_examples.cpp
  LIBS labseq_runtime labseq_builtins labseq_lang_internals nlohmann_json::nlohmann_json)
target_compile_definitions(labseq_test_lang PRIVATE LABSEQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

labseq_add_bench(bench_lint SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_lint.cpp ${CMAKE_SOURCE_DIR}/cli/huge_heap.cpp
                 LIBS labseq_runtime labseq_builtins)
if(TARGET bench_lint)
  target_compile_definitions(bench_lint PRIVATE LABSEQ_BINARY="$<TARGET_FILE:labseq>")
  add_dependencies(bench_lint labseq)
endif()

labseq_add_test(labseq_test_statecheck SOURCES table2.cpp test_sequences.cpp test_restrict.cpp
  LIBS labseq_runtime labseq_builtins)
labseq_add_bench(bench_statecheck SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_statecheck.cpp table2.cpp
  LIBS labseq_runtime labseq_builtins)

# `labseq lint` as a process: every diagnostic by default, --max-errors, linting nothing.
labseq_add_test(labseq_test_lint_cli SOURCES test_lint_cli.cpp
  LIBS labseq_runtime labseq_builtins nlohmann_json::nlohmann_json)
target_compile_definitions(labseq_test_lint_cli PRIVATE LABSEQ_BINARY="$<TARGET_FILE:labseq>")
add_dependencies(labseq_test_lint_cli labseq)
# The formatter: its layout, and the same program from every shipped script before and after.
labseq_add_test(labseq_test_format SOURCES test_format.cpp LIBS labseq_runtime labseq_builtins)
target_compile_definitions(labseq_test_format PRIVATE LABSEQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
labseq_add_bench(bench_fmt SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_fmt.cpp ${CMAKE_SOURCE_DIR}/cli/huge_heap.cpp LIBS labseq_lang)
if(TARGET bench_fmt)
  target_compile_definitions(bench_fmt PRIVATE LABSEQ_BINARY="$<TARGET_FILE:labseq>")
  add_dependencies(bench_fmt labseq)
endif()
