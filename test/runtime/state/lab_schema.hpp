// The attributes of Table II, shared by the tests, the crash child and the benchmark.
#pragma once

#include "runtime/state/schema.hpp"

namespace labseq::state::testing {

inline std::vector<AttributeSpec> labSpecs() {
  return {
      {"holding", {"false", "charger", "sampler", "pipette", "scanner"}, "charger", false},
      {"gripper", {"empty", "nunc", "cedex"}, "empty", false},
      {"tubeempty", {"true", "false"}, "true", true},
      {"centrifugeloaded", {"false", "true"}, "false", true},
      {"fridge", {"closed", "open"}, "closed", false},
  };
}

inline Schema labSchema() { return Schema::create(labSpecs()).value(); }

// "holding=charger, gripper=empty" as conditions of `s` (the text must parse).
inline std::vector<Condition> conds(const Schema& s, const char* text) { return s.parseConditions(text).value(); }

}  // namespace labseq::state::testing
