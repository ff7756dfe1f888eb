// The on-disk format of a journal: creating a new file and comparing its stored attribute schema.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "state/result.hpp"
#include "state/schema.hpp"

namespace labseq::state {

// One row of the `attributes` table; the domain is stored comma-separated (values are identifiers).
struct StoredAttribute {
  std::string domain;
  std::string initial;
  bool reasonability = false;
};

// Builds a complete journal beside `path` and links it into place; fails if `path` appears meanwhile.
std::optional<Error> create_journal(const std::filesystem::path& path, const Schema& schema);

// Every difference between the stored attributes and `schema`, "; "-separated; empty if equal.
std::string schema_differences(const std::map<std::string, StoredAttribute>& stored, const Schema& schema);

}  // namespace labseq::state
