# find_package(labseq) from an installed tree: install into a scratch prefix, build a consumer.
# A sanitizer build installs instrumented libraries: the consumer then links the sanitizers too.
set(consumer_link_flags "")
if(LABSEQ_SANITIZE)
  set(consumer_link_flags "-fsanitize=address,undefined")
endif()
add_test(NAME install_find_package
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DPREFIX=${CMAKE_BINARY_DIR}/install-test "-DLINK_FLAGS=${consumer_link_flags}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.cmake)
