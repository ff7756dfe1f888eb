# install(EXPORT) and a package config, so that a host program can
#   find_package(labseq REQUIRED)  and link  labseq::labseq_runtime labseq::labseq_builtins
# Only the embedding API is installed: the headers below and the project headers they include,
# found by following their quoted includes (so a header the API stops needing stops being installed).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(LABSEQ_API_HEADERS runtime/labseq.hpp builtins/standard.hpp builtins/robot.hpp)

# The API headers and every project header they include, transitively (paths from the root).
function(labseq_header_closure out)
  set(todo ${ARGN})
  set(seen "")
  while(todo)
    list(POP_FRONT todo header)
    if(header IN_LIST seen)
      continue()
    endif()
    if(NOT EXISTS ${PROJECT_SOURCE_DIR}/${header})
      message(FATAL_ERROR "installed header ${header} is not in the source tree (a generated header in the public API?)")
    endif()
    list(APPEND seen ${header})
    set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${header})
    file(STRINGS ${PROJECT_SOURCE_DIR}/${header} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
    foreach(line IN LISTS lines)
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]*)\".*" "\\1" inc "${line}")
      list(APPEND todo ${inc})
    endforeach()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

labseq_header_closure(api_headers ${LABSEQ_API_HEADERS})
foreach(header IN LISTS api_headers)
  get_filename_component(dir ${header} DIRECTORY)
  install(FILES ${PROJECT_SOURCE_DIR}/${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/labseq/${dir})
endforeach()

set(LABSEQ_EXPORTED labseq_common labseq_vm labseq_lang labseq_state labseq_runtime labseq_builtins)
install(TARGETS ${LABSEQ_EXPORTED} EXPORT labseqTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS labseq RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT labseqTargets NAMESPACE labseq:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/labseq)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/labseqConfig.cmake.in ${CMAKE_BINARY_DIR}/labseqConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/labseq)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/labseqConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/labseqConfig.cmake ${CMAKE_BINARY_DIR}/labseqConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/labseq)
