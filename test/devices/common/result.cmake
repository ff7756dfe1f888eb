# The common Result/Error and ActionStatus (devices/common), included from test/devices/CMakeLists.txt.
labseq_add_test(labseq_test_result SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_result.cpp LIBS labseq_common)
