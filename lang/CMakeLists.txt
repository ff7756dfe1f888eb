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

add_library(labseq_lang STATIC
  source.cpp diagnostics.cpp units.cpp lexer.cpp parse.cpp ast_builder.cpp declarations.cpp compiler.cpp statecheck.cpp
  ${GEN}/parser.cpp ${GEN}/lexer_next.hpp)
target_include_directories(labseq_lang PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/gen>
  $<INSTALL_INTERFACE:include/labseq>)
target_link_libraries(labseq_lang PUBLIC labseq_vm nlohmann_json::nlohmann_json Eigen3::Eigen)
labseq_target_defaults(labseq_lang)
# The generated parser's driver calls small stack helpers once a token; at -O2 GCC leaves them
# out of line. -O3 inlines them (bench_lint: about 4% fewer instructions in all).
set_source_files_properties(${GEN}/parser.cpp PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release,RelWithDebInfo>:-O3>")
