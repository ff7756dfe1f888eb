#pragma once
// The state schema of the shipped scripts (scripts, stdlib), as the host derives it: for tests that
// open or write a lab journal themselves.
#include <doctest/doctest.h>

#include "builtins/standard.hpp"
#include "runtime/database.hpp"
#include "runtime/journaled_gate.hpp"
#include "runtime/state/schema.hpp"

namespace labseq::test {

inline state::Schema scriptSchema() {
  vm::BuiltinTable table;
  builtins::registerStandard(table, nullptr);
  Database db({"scripts", "stdlib"}, table, ChangeDetection::StatEveryFile);
  db.refresh();
  REQUIRE(db.lastGood());
  auto schema = schemaOf(*db.lastGood());
  REQUIRE(schema.ok());
  return std::move(*schema);
}

}  // namespace labseq::test
