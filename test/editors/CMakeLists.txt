# editors/: the VS Code extension's grammar under vscode-tmgrammar-test (npm ci, then the test).
add_test(NAME labseq_test_grammar
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_grammar.sh ${CMAKE_SOURCE_DIR}/editors/vscode ${CMAKE_BINARY_DIR}/tmp/grammar)
