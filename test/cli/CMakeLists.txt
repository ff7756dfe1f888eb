# The labseq program's huge-page heap, in a process of its own.
labseq_add_test(labseq_test_heap SOURCES test_huge_heap.cpp ${CMAKE_SOURCE_DIR}/cli/huge_heap.cpp)

# labseq state / journal / serve on the journal, as processes (cli/cmd_state.cpp).
if(TARGET labseq)
  labseq_add_test(labseq_test_state_cli SOURCES test_state_cli.cpp LIBS labseq_state SQLite::SQLite3)
  add_dependencies(labseq_test_state_cli labseq)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/tmp/cli)
  target_compile_definitions(labseq_test_state_cli PRIVATE LABSEQ_BIN="$<TARGET_FILE:labseq>"
                                                         LABSEQ_CLI_TEST_TMP="${CMAKE_BINARY_DIR}/tmp/cli")
endif()
# labseq lsp, as a child process spoken to over pipes (protocol level).
if(TARGET labseq)
  labseq_add_test(labseq_test_lsp SOURCES test_lsp.cpp LIBS labseq_runtime labseq_builtins nlohmann_json::nlohmann_json)
  add_dependencies(labseq_test_lsp labseq)
  target_compile_definitions(labseq_test_lsp PRIVATE LABSEQ_BIN="$<TARGET_FILE:labseq>" LABSEQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
# The same server under Neovim's built-in LSP client (nvim --headless), through editors/nvim.
if(TARGET labseq)
  add_test(NAME labseq_test_lsp_nvim COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_lsp_nvim.sh $<TARGET_FILE:labseq> ${CMAKE_SOURCE_DIR})
endif()
if(TARGET labseq)
  labseq_add_bench(bench_lsp SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_lsp.cpp LIBS nlohmann_json::nlohmann_json)
endif()
if(TARGET bench_lsp)
  target_compile_definitions(bench_lsp PRIVATE LABSEQ_BINARY="$<TARGET_FILE:labseq>")
  add_dependencies(bench_lsp labseq)
endif()
# labseq fmt as a process; and CI's check that the shipped scripts are in the canonical layout.
labseq_add_test(labseq_test_fmt_cli SOURCES test_fmt.cpp)
target_compile_definitions(labseq_test_fmt_cli PRIVATE LABSEQ_BIN="$<TARGET_FILE:labseq>")
add_dependencies(labseq_test_fmt_cli labseq)
add_test(NAME labseq_fmt_check_shipped COMMAND labseq fmt --check scripts stdlib WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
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
# labseq dryrun as a process: FUNCTION ARGS, --state, --db, unknown functions, refusals.
if(TARGET labseq)
  labseq_add_test(labseq_test_dryrun_cli SOURCES test_dryrun_cli.cpp)
  add_dependencies(labseq_test_dryrun_cli labseq)
  target_compile_definitions(labseq_test_dryrun_cli PRIVATE LABSEQ_BIN="$<TARGET_FILE:labseq>")
  # A robot file's drivers through dryrun and serve as processes.
  labseq_add_test(labseq_test_robot_file_cli SOURCES test_robot_file_cli.cpp)
  add_dependencies(labseq_test_robot_file_cli labseq)
  target_compile_definitions(labseq_test_robot_file_cli PRIVATE LABSEQ_BIN="$<TARGET_FILE:labseq>")
endif()
