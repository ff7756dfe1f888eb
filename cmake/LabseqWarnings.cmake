# One place for warning and sanitizer flags and the one include root; every labseq target calls
# labseq_target_defaults(), every library is made with labseq_add_library().
add_library(labseq_flags INTERFACE)
target_compile_options(labseq_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(LABSEQ_WERROR)
  target_compile_options(labseq_flags INTERFACE -Werror)
endif()
if(LABSEQ_SANITIZE)
  target_compile_options(labseq_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(labseq_flags INTERFACE -fsanitize=address,undefined)
endif()

# Every project header is included by its path from the repository root ("devices/arm/ik.hpp");
# generated headers by their path under the build tree's gen/ folder ("lang/parser.hpp").
function(labseq_target_defaults target)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:labseq_flags>)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
endfunction()

# A library of the project. Usage: labseq_add_library(name STATIC|INTERFACE sources...)
function(labseq_add_library name type)
  add_library(${name} ${type} ${ARGN})
  if(type STREQUAL "INTERFACE")
    target_include_directories(${name} INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/labseq>)
  else()
    target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/labseq>)
    labseq_target_defaults(${name})
  endif()
endfunction()

# Tests that replace the global operator new/delete to count allocations: GCC's
# -Wmismatched-new-delete then sees its own operator new paired with our delete and warns falsely.
function(labseq_counts_allocations)
  set_source_files_properties(${ARGN} DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                              PROPERTIES COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-Wno-mismatched-new-delete>")
endfunction()

# A doctest executable registered with CTest. Usage: labseq_add_test(name SOURCES ... LIBS ...)
function(labseq_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} doctest::doctest labseq_doctest_main)
  labseq_target_defaults(${name})
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endfunction()

# A benchmark executable (Google Benchmark or a plain harness that prints its figures).
function(labseq_add_bench name)
  if(NOT LABSEQ_BENCH)
    return()
  endif()
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS})
  labseq_target_defaults(${name})
endfunction()
