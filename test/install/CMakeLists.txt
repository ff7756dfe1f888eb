# find_package(labseq) from an installed tree: install into a scratch prefix, build a consumer.
add_test(NAME install_find_package
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DPREFIX=${CMAKE_BINARY_DIR}/install-test -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.cmake)
