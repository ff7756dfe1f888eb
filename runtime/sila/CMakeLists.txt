# labseq_sila: the SiLA 2 server of `labseq serve` (docs/sila.md) over the runtime loop of
# runtime/control. Each feature's .proto is generated from its FDL at build time
# (fdl_to_proto.py, SiLA 2 Part B), so the two cannot drift; protoc compiles the messages for the
# server (labseq_sila_proto) and grpc_cpp_plugin the typed stubs only the tests' client uses
# (labseq_sila_stubs): the server handles every call with gRPC's generic API, the Table II actions
# feature included, whose FDL is made at start from the script database.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_program(LABSEQ_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
find_program(LABSEQ_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)

set(sila_std ${CMAKE_CURRENT_SOURCE_DIR}/standard)
set(sila_gen ${CMAKE_BINARY_DIR}/gen/runtime/sila)
file(MAKE_DIRECTORY ${sila_gen})
# The feature definitions labseq serves (the standard's, as vendored, and labseq's own).
set(LABSEQ_SILA_FDLS
  ${sila_std}/feature_definitions/org/silastandard/core/SiLAService.sila.xml
  ${sila_std}/feature_definitions/org/silastandard/core/LockController.sila.xml
  ${sila_std}/feature_definitions/org/silastandard/core/SimulationController.sila.xml
  ${sila_std}/feature_definitions/org/silastandard/core/commands/CancelController.sila.xml
  ${sila_std}/feature_definitions/org/silastandard/core/commands/PauseController.sila.xml
  ${CMAKE_CURRENT_SOURCE_DIR}/features/FunctionRunner.sila.xml
  ${CMAKE_CURRENT_SOURCE_DIR}/features/StateMachineService.sila.xml
  ${CMAKE_CURRENT_SOURCE_DIR}/features/EmergencyStopController.sila.xml
  CACHE INTERNAL "the FDLs labseq serves")

configure_file(${sila_std}/protobuf/SiLAFramework.proto ${sila_gen}/SiLAFramework.proto COPYONLY)
set(protos ${sila_gen}/SiLAFramework.proto)
foreach(fdl IN LISTS LABSEQ_SILA_FDLS)
  get_filename_component(name ${fdl} NAME)
  string(REPLACE ".sila.xml" "" feature ${name})
  add_custom_command(OUTPUT ${sila_gen}/${feature}.proto
    COMMAND ${LABSEQ_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/fdl_to_proto.py ${fdl} ${sila_gen}/${feature}.proto
    DEPENDS ${fdl} ${CMAKE_CURRENT_SOURCE_DIR}/fdl_to_proto.py
    COMMENT "SiLA 2: ${feature}.proto from its feature definition")
  list(APPEND protos ${sila_gen}/${feature}.proto)
endforeach()
set(LABSEQ_SILA_PROTOS ${protos} CACHE INTERNAL "the generated .proto files (the tests' Python client uses them too)")

set(msg_srcs "")
set(stub_srcs "")
foreach(proto IN LISTS protos)
  get_filename_component(base ${proto} NAME_WE)
  add_custom_command(OUTPUT ${sila_gen}/${base}.pb.cc ${sila_gen}/${base}.pb.h
    COMMAND protobuf::protoc -I${sila_gen} --cpp_out=${sila_gen} ${proto}
    DEPENDS ${proto} ${sila_gen}/SiLAFramework.proto
    COMMENT "protoc: ${base}.proto")
  list(APPEND msg_srcs ${sila_gen}/${base}.pb.cc)
  if(NOT base STREQUAL "SiLAFramework")
    add_custom_command(OUTPUT ${sila_gen}/${base}.grpc.pb.cc ${sila_gen}/${base}.grpc.pb.h
      COMMAND protobuf::protoc -I${sila_gen} --grpc_out=${sila_gen} --plugin=protoc-gen-grpc=${LABSEQ_GRPC_CPP_PLUGIN} ${proto}
      DEPENDS ${proto} ${sila_gen}/SiLAFramework.proto
      COMMENT "grpc_cpp_plugin: ${base}.proto")
    list(APPEND stub_srcs ${sila_gen}/${base}.grpc.pb.cc)
  endif()
endforeach()

# Generated code: not ours, so without the project's warnings (included as system headers).
add_library(labseq_sila_proto STATIC ${msg_srcs})
target_include_directories(labseq_sila_proto SYSTEM PUBLIC ${sila_gen})
target_link_libraries(labseq_sila_proto PUBLIC protobuf::libprotobuf)
add_library(labseq_sila_stubs STATIC ${stub_srcs})
target_link_libraries(labseq_sila_stubs PUBLIC labseq_sila_proto gRPC::grpc++)

# The FDLs as the program serves them (GetFeatureDefinition).
add_custom_command(OUTPUT ${sila_gen}/builtin_features.cpp
  COMMAND ${LABSEQ_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/embed_fdls.py ${sila_gen}/builtin_features.cpp ${LABSEQ_SILA_FDLS}
  DEPENDS ${LABSEQ_SILA_FDLS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_fdls.py
  COMMENT "SiLA 2: embedding the feature definitions")

labseq_add_library(labseq_sila STATIC sila_server.cpp sila_error.cpp server_identity.cpp actions_feature.cpp ${sila_gen}/builtin_features.cpp)
target_link_libraries(labseq_sila PUBLIC labseq_control labseq_sila_proto PRIVATE labseq_sila_discovery labseq_lang gRPC::grpc++ nlohmann_json::nlohmann_json)
