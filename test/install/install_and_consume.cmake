# Installs the build tree into PREFIX, then configures, builds and runs the consumer project.
file(REMOVE_RECURSE ${PREFIX})
foreach(step
    "${CMAKE_COMMAND};--install;${BUILD_DIR};--prefix;${PREFIX}"
    "${CMAKE_COMMAND};-S;${SOURCE_DIR};-B;${PREFIX}/consumer-build;-DCMAKE_PREFIX_PATH=${PREFIX};-DCMAKE_EXE_LINKER_FLAGS=${LINK_FLAGS}"
    "${CMAKE_COMMAND};--build;${PREFIX}/consumer-build"
    "${PREFIX}/consumer-build/consumer")
  execute_process(COMMAND ${step} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${step}\n${out}\n${err}")
  endif()
endforeach()
message(STATUS "consumer ran: ${out}")
