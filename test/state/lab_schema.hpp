// The attributes of Table II, shared by the tests, the crash child and the benchmark.
#pragma once

#include "state/schema.hpp"

namespace labseq::state::testing {

inline std::vector<AttributeSpec> lab_specs() {
  return {
      {"holding", {"false", "charger", "sampler", "pipette", "scanner"}, "charger", false},
      {"gripper", {"empty", "nunc", "cedex"}, "empty", false},
      {"tubeempty", {"true", "false"}, "true", true},
      {"centrifugeloaded", {"false", "true"}, "false", true},
      {"fridge", {"closed", "open"}, "closed", false},
  };
}

inline Schema lab_schema() { return Schema::create(lab_specs()).value(); }

}  // namespace labseq::state::testing
