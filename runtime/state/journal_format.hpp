// The on-disk format of a journal: creating a new file and comparing its stored attribute schema.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "devices/common/result.hpp"
#include "runtime/state/schema.hpp"

namespace labseq::state {
namespace sql {
class Db;
}

// One row of the `attributes` table; the domain is stored comma-separated (values are identifiers).
struct StoredAttribute {
  std::string domain;
  std::string initial;
  bool reasonability = false;
};

// Writes the watermark of a new journal, builds the journal beside `path` and links it into place;
// fails if `path` appears meanwhile, or if the watermark there belongs to an earlier history.
std::optional<Error> createJournal(const std::filesystem::path& path, const Schema& schema);

// Rewrites the stored schema to `schema` in one transaction (see SchemaChange::Migrate); returns
// sqlite's message on failure, after rolling back.
std::optional<std::string> migrateSchema(const sql::Db& db, const std::map<std::string, StoredAttribute>& stored,
                                          const Schema& schema, const std::string& differences);

// Every difference between the stored attributes and `schema`, "; "-separated; empty if equal.
std::string schemaDifferences(const std::map<std::string, StoredAttribute>& stored, const Schema& schema);

}  // namespace labseq::state
