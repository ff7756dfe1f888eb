// The one status of anything that takes time (docs/CONVENTIONS.md), in the shape of
// BehaviorTree.CPP's stateful actions: start validates everything and refuses before anything
// moves, step / poll advances the action by one period, halt brings it to a controlled stop.
// A builtin's start and running (runtime/vm/builtin.hpp) return Running, Succeeded or Failed.
// Layer 0: includes nothing else of the project.
#pragma once

#include <cstdint>

namespace labseq {

enum class ActionStatus : uint8_t {
  Idle,       // no action: nothing started, or the last one already reported its end; never returned by a builtin
  Running,    // started, not finished: step or poll it again
  Succeeded,  // finished as asked
  Failed,     // refused at start or failed while running; the engine's message says why
};

}  // namespace labseq
