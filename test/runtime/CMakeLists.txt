# The VM: calls, parameters, callif, transforms, suspension, abort, state gate, limits, and no heap
# allocation while a function runs (test_alloc.cpp replaces operator new/delete for this executable).
labseq_add_test(labseq_test_vm SOURCES
  test_vm.cpp
  test_alloc.cpp
  LIBS labseq_runtime labseq_builtins)

labseq_add_bench(bench_vm SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_vm.cpp LIBS labseq_runtime)
labseq_counts_allocations(test_alloc.cpp)

# The labseq program's huge-page heap, in a process of its own.
labseq_add_test(labseq_test_heap SOURCES test_huge_heap.cpp ${CMAKE_SOURCE_DIR}/cli/huge_heap.cpp)
target_include_directories(labseq_test_heap PRIVATE ${CMAKE_SOURCE_DIR})
