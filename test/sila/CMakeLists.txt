# SiLA 2 beside the server (issue 16): the self-signed certificate, mDNS discovery through the Avahi
# daemon, every feature definition against the standard's schema, and the standard client (Python
# gRPC, stubs generated at test time) against `labseq serve`.
find_package(OpenSSL REQUIRED)
set(sila_tmp ${CMAKE_BINARY_DIR}/tmp/sila)
file(MAKE_DIRECTORY ${sila_tmp})

labseq_add_test(labseq_test_sila_certificate SOURCES test_certificate.cpp LIBS labseq_sila_discovery OpenSSL::Crypto)
target_compile_definitions(labseq_test_sila_certificate PRIVATE LABSEQ_SILA_TEST_TMP="${sila_tmp}")

# Its own main: exit code 77 (skipped, loudly) where no Avahi daemon runs at all.
add_executable(labseq_test_sila_discovery test_discovery.cpp)
target_link_libraries(labseq_test_sila_discovery PRIVATE labseq_sila_discovery doctest::doctest)
labseq_target_defaults(labseq_test_sila_discovery)
target_compile_definitions(labseq_test_sila_discovery PRIVATE LABSEQ_SILA_TEST_TMP="${sila_tmp}")
add_test(NAME labseq_test_sila_discovery COMMAND labseq_test_sila_discovery WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(labseq_test_sila_discovery PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME labseq_test_sila_discovery_no_daemon COMMAND labseq_test_sila_discovery -tc=*no?Avahi?daemon*
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(labseq_test_sila_discovery_no_daemon PROPERTIES
  ENVIRONMENT "LABSEQ_SILA_NO_DAEMON=1;DBUS_SYSTEM_BUS_ADDRESS=unix:path=/nonexistent/labseq-no-dbus")

# Every FDL in runtime/sila/ (the standard's and labseq's) against the standard's schema; and the
# check itself fails on an invalid one. The FDLs the server generates at start are validated by the
# client test, which fetches them with GetFeatureDefinition.
set(fdl_schema ${CMAKE_SOURCE_DIR}/runtime/sila/standard/schema/FeatureDefinition.xsd)
add_test(NAME labseq_test_sila_fdl_schema
         COMMAND ${CMAKE_COMMAND} -DSCHEMA=${fdl_schema} -DROOTS=${CMAKE_SOURCE_DIR}/runtime/sila
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/validate_fdls.cmake)
add_test(NAME labseq_test_sila_fdl_schema_rejects
         COMMAND ${CMAKE_COMMAND} -DSCHEMA=${fdl_schema} -DROOTS=${CMAKE_CURRENT_SOURCE_DIR}/invalid
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/validate_fdls.cmake)
set_tests_properties(labseq_test_sila_fdl_schema_rejects PROPERTIES
  PASS_REGULAR_EXPRESSION "does not validate: [^\n]*/MissingIdentifier\\.sila\\.xml\n[^\n]*Expected is \\( \\{http://www\\.sila-standard\\.org\\}Identifier")

# The standard client: /usr/bin/python3 with Debian's grpcio, stubs generated at test time (into the
# build tree) from the .proto files the server's build derives from the FDLs (LABSEQ_SILA_PROTOS,
# runtime/sila), against `labseq serve`. Exit 77 (skipped, loudly) where no Avahi daemon runs.
if(TARGET labseq AND DEFINED LABSEQ_SILA_PROTOS)
  list(GET LABSEQ_SILA_PROTOS 0 sila_first_proto)
  get_filename_component(sila_proto_dir ${sila_first_proto} DIRECTORY)
  add_test(NAME labseq_test_sila_client
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sila_client_test.py
                   --labseq $<TARGET_FILE:labseq> --protos ${sila_proto_dir}
                   --fdl-to-proto ${CMAKE_SOURCE_DIR}/runtime/sila/fdl_to_proto.py --schema ${fdl_schema}
                   --work ${sila_tmp}/client
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(labseq_test_sila_client PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 COST 500
    ENVIRONMENT "PYTHONPYCACHEPREFIX=${CMAKE_BINARY_DIR}/pycache")
endif()
