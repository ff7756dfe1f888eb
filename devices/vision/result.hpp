// The engines' shared value-or-error types (devices/common/result.hpp), in this engine's namespace.
#pragma once

#include "devices/common/result.hpp"

namespace labseq::vision {

using devices::Error;
using devices::Result;
using devices::Status;

}  // namespace labseq::vision
