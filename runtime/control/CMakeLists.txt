# labseq_control: the runtime loop (Engine) over the one host and the one control lock, below every
# transport (the JSON-RPC server, the SiLA 2 server): no policy is written twice.
find_package(nlohmann_json REQUIRED)
labseq_add_library(labseq_control STATIC engine.cpp control_lock.cpp)
target_link_libraries(labseq_control PUBLIC labseq_runtime labseq_builtins nlohmann_json::nlohmann_json Threads::Threads)
