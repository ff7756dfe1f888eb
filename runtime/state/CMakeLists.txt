# Live attribute state machine and its durable SQLite journal (docs/state.md).
labseq_add_library(labseq_state STATIC
  file_lock.cpp
  journal.cpp
  journal_format.cpp
  journal_writer.cpp
  record.cpp
  schema.cpp
  sqlite.cpp
  state_machine.cpp
  watermark.cpp)
target_link_libraries(labseq_state PUBLIC labseq_common SQLite::SQLite3 Threads::Threads PRIVATE nlohmann_json::nlohmann_json)
