# Front end: every check of the language contract with its exact diagnostic, hostile input,
# the three output formats and the incremental script database.
labseq_add_test(labseq_test_lang SOURCES
  test_syntax.cpp
  test_numbers.cpp
  test_names.cpp
  test_arguments.cpp
  test_structure.cpp
  test_formats.cpp
  test_hostile.cpp
  test_database.cpp
  test_database_watch.cpp
  test_doc_examples.cpp
  LIBS labseq_runtime labseq_builtins nlohmann_json::nlohmann_json)
target_compile_definitions(labseq_test_lang PRIVATE LABSEQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

labseq_add_bench(bench_lint SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_lint.cpp ${CMAKE_SOURCE_DIR}/cli/huge_heap.cpp
                 LIBS labseq_runtime labseq_builtins)
if(TARGET bench_lint)
  target_compile_definitions(bench_lint PRIVATE LABSEQ_BINARY="$<TARGET_FILE:labseq>")
  add_dependencies(bench_lint labseq)
endif()
