# The VM: calls, parameters, callif, transforms, suspension, abort, state gate, limits, and no heap
# allocation while a function runs (test_alloc.cpp replaces operator new/delete for this executable).
labseq_add_test(labseq_test_vm SOURCES
  test_vm.cpp
  test_alloc.cpp
  LIBS labseq_runtime labseq_builtins)

# The script database: incremental re-checks, the directory watch and its fallbacks.
labseq_add_test(labseq_test_database SOURCES test_database.cpp test_database_watch.cpp test_database_incremental.cpp
  LIBS labseq_runtime labseq_builtins)
target_compile_definitions(labseq_test_database PRIVATE LABSEQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

labseq_add_bench(bench_vm SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_vm.cpp LIBS labseq_runtime)
labseq_counts_allocations(test_alloc.cpp)

add_subdirectory(state)
add_subdirectory(server)
add_subdirectory(sila)
