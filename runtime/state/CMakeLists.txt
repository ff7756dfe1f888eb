# Live attribute state machine and its durable SQLite journal (docs/state.md).
add_library(labseq_state STATIC
  file_lock.cpp
  journal.cpp
  journal_format.cpp
  record.cpp
  schema.cpp
  sqlite.cpp
  state_machine.cpp)
target_include_directories(labseq_state PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/runtime>
  $<INSTALL_INTERFACE:include/labseq/runtime>)
target_link_libraries(labseq_state PUBLIC SQLite::SQLite3 PRIVATE nlohmann_json::nlohmann_json)
labseq_target_defaults(labseq_state)
