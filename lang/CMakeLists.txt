# The .seq front end: lexer (re2c), parser (Bison), AST, checks, state checker, compiler.
set(GEN ${CMAKE_CURRENT_BINARY_DIR}/gen/lang)
file(MAKE_DIRECTORY ${GEN})
add_custom_command(
  OUTPUT ${GEN}/parser.cpp ${GEN}/parser.hpp
  COMMAND ${BISON_EXECUTABLE} -Wall -Werror --header=${GEN}/parser.hpp -o ${GEN}/parser.cpp ${CMAKE_CURRENT_SOURCE_DIR}/parser.yy
  DEPENDS parser.yy
  COMMENT "Bison: lang/parser.yy")
add_custom_command(
  OUTPUT ${GEN}/lexer_next.hpp
  COMMAND ${RE2C_EXECUTABLE} -W -Werror --bit-vectors --no-generation-date -o ${GEN}/lexer_next.hpp ${CMAKE_CURRENT_SOURCE_DIR}/lexer.re
  DEPENDS lexer.re ${GEN}/parser.hpp
  COMMENT "re2c: lang/lexer.re")

labseq_add_library(labseq_lang STATIC
  source.cpp diagnostics.cpp lexer.cpp parse.cpp ast_builder.cpp declarations.cpp compiler.cpp statecheck.cpp
  layout.cpp format.cpp
  ${GEN}/parser.cpp ${GEN}/lexer_next.hpp)
# The generated parser and lexer are internals: only the front end's own tests and fuzz harnesses
# include them (through labseq_lang_internals).
target_include_directories(labseq_lang PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(labseq_lang PUBLIC labseq_vm labseq_common Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
add_library(labseq_lang_internals INTERFACE)
target_include_directories(labseq_lang_internals INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(labseq_lang_internals INTERFACE labseq_lang)
# The generated parser's driver calls small stack helpers once a token; at -O2 GCC leaves them
# out of line. -O3 inlines them (bench_lint: about 4% fewer instructions in all).
set_source_files_properties(${GEN}/parser.cpp PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release,RelWithDebInfo>:-O3>")
