# labseq_server: the JSON-RPC server of `labseq serve` (docs/server.md) over the runtime loop of
# runtime/control, and a small blocking client (the REPL's --connect mode and the tests). Standalone Asio + OpenSSL.
find_package(OpenSSL REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
find_package(nlohmann_json REQUIRED)

labseq_add_library(labseq_server STATIC protocol.cpp auth.cpp server.cpp client.cpp)
target_include_directories(labseq_server SYSTEM PRIVATE ${ASIO_INCLUDE_DIR})
target_compile_definitions(labseq_server PRIVATE ASIO_STANDALONE=1)
target_link_libraries(labseq_server PUBLIC labseq_control labseq_runtime labseq_builtins nlohmann_json::nlohmann_json OpenSSL::SSL OpenSSL::Crypto Threads::Threads)
