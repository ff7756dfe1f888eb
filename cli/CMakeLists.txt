# The one command-line program, labseq.
add_executable(labseq main.cpp huge_heap.cpp cmd_lint.cpp cmd_disasm.cpp cmd_state.cpp cmd_dryrun.cpp cmd_vision.cpp cmd_fmt.cpp lint_support.cpp)
target_link_libraries(labseq PRIVATE labseq_runtime labseq_builtins labseq_lab labseq_vision CLI11::CLI11)
labseq_target_defaults(labseq)
set_target_properties(labseq PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# labseq serve / labseq repl (runtime/server, the simulated lab, libedit).
target_sources(labseq PRIVATE cmd_serve.cpp cmd_repl.cpp)
target_link_libraries(labseq PRIVATE labseq_server labseq_sila labseq_sila_discovery labseq_lab edit)
# labseq lsp: the language server (JSON-RPC over stdio).
target_sources(labseq PRIVATE cmd_lsp.cpp lsp_protocol.cpp lsp_text.cpp lsp_context.cpp lsp_complete.cpp lsp_navigate.cpp lsp_server.cpp)
target_link_libraries(labseq PRIVATE nlohmann_json::nlohmann_json)
