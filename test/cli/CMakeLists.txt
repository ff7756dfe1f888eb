# The labseq program's huge-page heap, in a process of its own.
labseq_add_test(labseq_test_heap SOURCES test_huge_heap.cpp ${CMAKE_SOURCE_DIR}/cli/huge_heap.cpp)
# labseq fmt as a process; and CI's check that the shipped scripts are in the canonical layout.
labseq_add_test(labseq_test_fmt_cli SOURCES test_fmt.cpp)
target_compile_definitions(labseq_test_fmt_cli PRIVATE LABSEQ_BIN="$<TARGET_FILE:labseq>")
add_dependencies(labseq_test_fmt_cli labseq)
add_test(NAME labseq_fmt_check_shipped COMMAND labseq fmt --check scripts stdlib WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
