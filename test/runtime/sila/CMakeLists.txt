# The SiLA 2 server (runtime/sila) through a gRPC C++ client of the generated stubs, beside the
# JSON-RPC server on the same engine (test/runtime/server/fixture.hpp) and the fake robot.
set(sila_tmp ${CMAKE_BINARY_DIR}/tmp/sila)
file(MAKE_DIRECTORY ${sila_tmp})
labseq_add_test(labseq_test_sila SOURCES test_sila.cpp LIBS labseq_sila labseq_sila_stubs labseq_server labseq_builtins)
target_compile_definitions(labseq_test_sila PRIVATE LABSEQ_SERVER_TEST_TMP="${sila_tmp}")

# 50 SiLA clients following SampleManagement's progress with 20 Hz property reads (loop misses),
# and a non-observable call's round trip beside JSON-RPC's.
if(TARGET labseq_lab)
  labseq_add_bench(bench_sila SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_sila.cpp LIBS labseq_sila labseq_sila_stubs labseq_server labseq_builtins labseq_lab)
  if(TARGET bench_sila)
    target_compile_definitions(bench_sila PRIVATE LABSEQ_SERVER_TEST_TMP="${sila_tmp}")
  endif()
endif()
