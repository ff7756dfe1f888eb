labseq_add_test(labseq_test_lab SOURCES test_lab.cpp test_sim_barcode_scanner.cpp test_sim_lab_devices.cpp test_sim_tool_camera.cpp LIBS labseq_lab labseq_runtime)
# The two longest tests (full dry runs; 2-3 min each under ASan) start first, so that ctest -j2
# runs the short ones beside them instead of after them.
set_tests_properties(labseq_test_lab PROPERTIES COST 1000)
labseq_add_test(labseq_test_lab_report SOURCES test_report.cpp LIBS labseq_lab labseq_runtime)
labseq_add_test(labseq_test_lab_inventory SOURCES test_inventory.cpp LIBS labseq_lab labseq_runtime labseq_state)
# Which inventory serve and the REPL start from: the journal's last inventory record, --inventory FILE.
labseq_add_test(labseq_test_lab_journal_inventory SOURCES test_journal_inventory.cpp LIBS labseq_lab labseq_runtime labseq_state)
# A robot file's drivers in place of their simulated twins.
labseq_add_test(labseq_test_lab_drivers SOURCES test_robot_drivers.cpp LIBS labseq_lab labseq_runtime)

labseq_add_bench(bench_lab SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_lab.cpp LIBS labseq_lab labseq_runtime)

# Issue 13's findings 1-7 through the dry run, the embedding API and the server in-process.
set(lab_tmp ${CMAKE_BINARY_DIR}/tmp/lab)
file(MAKE_DIRECTORY ${lab_tmp})
labseq_add_test(labseq_test_host_policy SOURCES test_host_policy.cpp LIBS labseq_lab labseq_runtime labseq_server labseq_builtins)
target_compile_definitions(labseq_test_host_policy PRIVATE LABSEQ_SERVER_TEST_TMP="${lab_tmp}")
set_tests_properties(labseq_test_host_policy PROPERTIES COST 1000)
# Issue 13's figure: the 25 steps one by one over the server against SampleManagement (docs/host.md).
labseq_add_bench(bench_one_by_one SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_one_by_one.cpp LIBS labseq_lab labseq_runtime labseq_server labseq_builtins)
if(TARGET bench_one_by_one)
  target_compile_definitions(bench_one_by_one PRIVATE LABSEQ_SERVER_TEST_TMP="${lab_tmp}")
endif()
