# Tests of labseq serve / labseq repl (runtime/server): protocol, rings, token file, the server over
# a fake robot, a bounded load run; with the simulated lab and the labseq program: the SIGKILL
# restart test, the Python process-control client and the REPL under tmux.
set(server_tmp ${CMAKE_BINARY_DIR}/tmp/server)
file(MAKE_DIRECTORY ${server_tmp})

labseq_add_test(labseq_test_server
  SOURCES test_protocol.cpp test_server.cpp test_load.cpp
  LIBS labseq_server labseq_builtins)
target_compile_definitions(labseq_test_server PRIVATE LABSEQ_SERVER_TEST_TMP="${server_tmp}")

if(TARGET labseq_lab AND TARGET labseq)
  labseq_add_test(labseq_test_server_process
    SOURCES test_process.cpp
    LIBS labseq_server labseq_builtins)
  add_dependencies(labseq_test_server_process labseq)
  target_compile_definitions(labseq_test_server_process PRIVATE
    LABSEQ_SERVER_TEST_TMP="${server_tmp}"
    LABSEQ_BIN="$<TARGET_FILE:labseq>"
    LABSEQ_CLIENT_PY="${CMAKE_CURRENT_SOURCE_DIR}/client.py")
endif()

if(TARGET labseq_lab)
  labseq_add_bench(bench_server SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_server.cpp LIBS labseq_server labseq_builtins labseq_lab)
endif()
if(TARGET bench_server)
  target_compile_definitions(bench_server PRIVATE LABSEQ_SERVER_TEST_TMP="${server_tmp}")
endif()

if(LABSEQ_FUZZ)
  add_executable(fuzz_protocol ${CMAKE_SOURCE_DIR}/test/fuzz/fuzz_protocol.cpp)
  target_link_libraries(fuzz_protocol PRIVATE labseq_server)
  target_compile_options(fuzz_protocol PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_protocol PRIVATE -fsanitize=fuzzer,address,undefined)
  labseq_target_defaults(fuzz_protocol)
endif()
