# libFuzzer harnesses for the front end. Built only with -DLABSEQ_FUZZ=ON and clang, in a build
# directory of their own: CC=clang CXX=clang++ cmake -S . -B build-fuzz -DLABSEQ_FUZZ=ON ...
# Run them with test/fuzz/smoke.sh BUILD_DIR SECONDS.
if(NOT LABSEQ_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LABSEQ_FUZZ needs clang: configure a separate build directory with CC=clang CXX=clang++")
endif()

# The libraries under test get coverage instrumentation and the sanitizers too.
set(LABSEQ_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
foreach(lib labseq_lang labseq_vm labseq_runtime labseq_builtins)
  target_compile_options(${lib} PRIVATE ${LABSEQ_FUZZ_FLAGS})
endforeach()

foreach(harness fuzz_lexer fuzz_parser fuzz_lint)
  add_executable(${harness} ${harness}.cpp)
  target_link_libraries(${harness} PRIVATE labseq_runtime labseq_builtins labseq_lang_internals)
  target_compile_options(${harness} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(${harness} PRIVATE -fsanitize=fuzzer,address,undefined)
  labseq_target_defaults(${harness})
endforeach()

# Seed corpus: the committed seeds plus the lab's scripts, copied at configure time.
set(FUZZ_CORPUS ${CMAKE_CURRENT_BINARY_DIR}/corpus)
file(REMOVE_RECURSE ${FUZZ_CORPUS})
file(MAKE_DIRECTORY ${FUZZ_CORPUS})
file(GLOB seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus/* ${CMAKE_SOURCE_DIR}/scripts/*.seq ${CMAKE_SOURCE_DIR}/scripts/actions/*.seq
     ${CMAKE_SOURCE_DIR}/stdlib/*.seq)
file(COPY ${seeds} DESTINATION ${FUZZ_CORPUS})
