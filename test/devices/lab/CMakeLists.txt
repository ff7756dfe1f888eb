labseq_add_test(labseq_test_lab SOURCES test_lab.cpp LIBS labseq_lab labseq_runtime)
labseq_add_test(labseq_test_lab_report SOURCES test_report.cpp LIBS labseq_lab labseq_runtime)

labseq_add_bench(bench_lab SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_lab.cpp LIBS labseq_lab labseq_runtime)
