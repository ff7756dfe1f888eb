// The wrist force/torque sensor as the arm controller sees it. Implementations: the simulated
// sensor (bias, noise and drift) and the ATI Net F/T-class driver (RDT over UDP). Readings are raw:
// the controller tares them (subtracts a reading taken at rest) before a force move.
#pragma once

#include <cstddef>
#include <cstdint>

#include "devices/arm/types.hpp"

namespace labseq::arm {

enum class SensorHealth : uint8_t { Ok, Silent, BadFrame, Disconnected, Saturated };

class ForceTorqueSensor {
 public:
  virtual ~ForceTorqueSensor() = default;
  // The newest raw wrench (N, Nm) at the sensor, in the TOOL frame. False when no sample arrived
  // since the last call. Never blocks, never allocates.
  virtual bool read(Vector6& wrench) = 0;
  virtual SensorHealth health() const = 0;
  // Why health() is not Ok, in the device's words (a driver's last error), written NUL-terminated
  // into `out`; empty when it cannot say more than health(). Called on the failure path only (a
  // driver may take its lock here).
  virtual void healthDetail(char* out, std::size_t size) const {
    if (size) out[0] = 0;
  }
};

}  // namespace labseq::arm
