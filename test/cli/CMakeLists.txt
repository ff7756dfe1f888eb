# The labseq program's huge-page heap, in a process of its own.
labseq_add_test(labseq_test_heap SOURCES test_huge_heap.cpp ${CMAKE_SOURCE_DIR}/cli/huge_heap.cpp)
# labseq teach as a process.
if(TARGET labseq)
  labseq_add_test(labseq_test_teach SOURCES test_teach.cpp)
  add_dependencies(labseq_test_teach labseq)
  target_compile_definitions(labseq_test_teach PRIVATE LABSEQ_BIN="$<TARGET_FILE:labseq>")
endif()
# labseq dryrun --report as a process; the page in headless Chromium.
if(TARGET labseq)
  labseq_add_test(labseq_test_dryrun_report SOURCES test_dryrun_report.cpp)
  add_dependencies(labseq_test_dryrun_report labseq)
  target_compile_definitions(labseq_test_dryrun_report PRIVATE LABSEQ_BIN="$<TARGET_FILE:labseq>")
endif()
