# Tests of labseq serve / labseq repl (runtime/server): protocol, rings, token file, the server over
# a fake robot, a bounded load run; with the simulated lab and the labseq program: the SIGKILL
# restart test, the Python process-control client and the REPL under tmux.
set(server_tmp ${CMAKE_BINARY_DIR}/tmp/server)
file(MAKE_DIRECTORY ${server_tmp})

labseq_add_test(labseq_test_server
  SOURCES test_protocol.cpp test_server.cpp test_load.cpp test_untrusted_text.cpp
  LIBS labseq_server labseq_builtins)
target_compile_definitions(labseq_test_server PRIVATE LABSEQ_SERVER_TEST_TMP="${server_tmp}")

# Hostile clients and the transport's limits: slow readers, idle and slow connections, deadlines,
# pre-auth buffers, log flooding, the TLS cipher policy (openssl s_client), the token file, lint's
# path. MALLOC_PERTURB_ makes a use-after-free in the server crash instead of passing unnoticed.
labseq_add_test(labseq_test_server_hostile
  SOURCES test_sessions.cpp test_tls_policy.cpp test_token_file.cpp test_limits.cpp
  LIBS labseq_server labseq_builtins)
target_compile_definitions(labseq_test_server_hostile PRIVATE LABSEQ_SERVER_TEST_TMP="${server_tmp}")
set_tests_properties(labseq_test_server_hostile PROPERTIES ENVIRONMENT "MALLOC_PERTURB_=165")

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

# bench_server: status load; bench_server_rt: the realtime loop under status pollers and journal observers.
foreach(b bench_server bench_server_rt)
  if(TARGET labseq_lab)
    labseq_add_bench(${b} SOURCES ${CMAKE_SOURCE_DIR}/test/bench/${b}.cpp LIBS labseq_server labseq_builtins labseq_lab)
  endif()
  if(TARGET ${b})
    target_compile_definitions(${b} PRIVATE LABSEQ_SERVER_TEST_TMP="${server_tmp}")
  endif()
endforeach()
# Hostile connections (auth + estop latency past them) and the long status soak (RSS, latency).
foreach(b bench_server_hostile bench_server_soak)
  labseq_add_bench(${b} SOURCES ${CMAKE_SOURCE_DIR}/test/bench/${b}.cpp LIBS labseq_server labseq_builtins)
  if(TARGET ${b})
    target_compile_definitions(${b} PRIVATE LABSEQ_SERVER_TEST_TMP="${server_tmp}")
  endif()
endforeach()

if(LABSEQ_FUZZ)
  add_executable(fuzz_protocol ${CMAKE_SOURCE_DIR}/test/fuzz/fuzz_protocol.cpp)
  target_link_libraries(fuzz_protocol PRIVATE labseq_server)
  target_compile_options(fuzz_protocol PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_protocol PRIVATE -fsanitize=fuzzer,address,undefined)
  labseq_target_defaults(fuzz_protocol)
endif()

# The one host through its front ends (issue 13): labseq serve over the protocol and labseq repl
# under tmux: step mode, the REPL's lock and :set, obstacle notices, typed errors, journaled
# messages and estops.
if(TARGET labseq_lab AND TARGET labseq)
  labseq_add_test(labseq_test_server_fronts
    SOURCES test_fronts.cpp
    LIBS labseq_server labseq_builtins)
  add_dependencies(labseq_test_server_fronts labseq)
  target_compile_definitions(labseq_test_server_fronts PRIVATE
    LABSEQ_SERVER_TEST_TMP="${server_tmp}"
    LABSEQ_BIN="$<TARGET_FILE:labseq>")
endif()

# A restart of labseq serve on its journal: the lab and the robot's inventory start from the
# journal's last inventory record; --inventory FILE wins; a damaged record stops the start.
if(TARGET labseq_lab AND TARGET labseq)
  labseq_add_test(labseq_test_server_restart_inventory
    SOURCES test_restart_inventory.cpp
    LIBS labseq_server labseq_builtins labseq_runtime)
  add_dependencies(labseq_test_server_restart_inventory labseq)
  target_compile_definitions(labseq_test_server_restart_inventory PRIVATE
    LABSEQ_SERVER_TEST_TMP="${server_tmp}"
    LABSEQ_BIN="$<TARGET_FILE:labseq>")
endif()
