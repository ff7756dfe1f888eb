# docs/example_host.cpp is the complete host program of docs/embedding.md: it must compile and run.
# A plain main() (not doctest): it exits non-zero if any of its checks fails.
add_executable(docs_example_host ${CMAKE_SOURCE_DIR}/docs/example_host.cpp)
target_link_libraries(docs_example_host PRIVATE labseq_runtime labseq_builtins)
labseq_target_defaults(docs_example_host)
add_test(NAME docs_example_host COMMAND docs_example_host)
