// Reads a journal with plain sqlite3, independently of the library, and replays it.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace labseq::state::testing {

using RawState = std::map<std::string, std::optional<std::string>>;  // nullopt = unknown

struct RawJournal {
  std::string error;           // non-empty if the file could not be read
  std::string integrity;       // PRAGMA integrity_check result
  std::vector<long long> seqs;  // in order
  RawState replayed;           // state after applying every change/override row to the initial values
  RawState snapshot;           // the snapshot table
  std::vector<std::string> openChanges;  // CHANGES text of start rows without an end row
  int oldValueMismatches = 0;           // change rows whose old_value is not the replayed value
  std::map<std::string, int> kinds;       // row count per kind
  bool contiguous() const;
  long long maxSeq() const { return seqs.empty() ? 0 : seqs.back(); }
};

RawJournal readRaw(const std::filesystem::path& path, const RawState& initial);

// The state a correct recovery must produce: the replayed state with open invocations' CHANGES unknown.
RawState expectedAfterRecovery(const RawJournal& raw);

}  // namespace labseq::state::testing
