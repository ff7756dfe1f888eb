# install(EXPORT) and a package config, so that a host program can
#   find_package(labseq REQUIRED)  and link  labseq::labseq_runtime labseq::labseq_builtins
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(LABSEQ_EXPORTED labseq_vm labseq_lang labseq_state labseq_runtime labseq_builtins)
install(TARGETS ${LABSEQ_EXPORTED} EXPORT labseqTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS labseq RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir lang runtime builtins)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/${dir} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/labseq
          FILES_MATCHING PATTERN "*.hpp" PATTERN "server" EXCLUDE)
endforeach()
install(FILES ${CMAKE_BINARY_DIR}/lang/gen/lang/parser.hpp ${CMAKE_BINARY_DIR}/lang/gen/lang/lexer_next.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/labseq/lang)
install(EXPORT labseqTargets NAMESPACE labseq:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/labseq)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/labseqConfig.cmake.in ${CMAKE_BINARY_DIR}/labseqConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/labseq)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/labseqConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/labseqConfig.cmake ${CMAKE_BINARY_DIR}/labseqConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/labseq)
