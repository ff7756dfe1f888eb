# The labseq program's huge-page heap, in a process of its own.
labseq_add_test(labseq_test_heap SOURCES test_huge_heap.cpp ${CMAKE_SOURCE_DIR}/cli/huge_heap.cpp)
