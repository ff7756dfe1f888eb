// The gripper as the arm controller sees it. Implementations: the simulated gripper and a
// Modbus (RTU or TCP) driver via libmodbus. Commands are asynchronous: poll read() for the result.
#pragma once

#include <cstddef>
#include <cstdint>

namespace labseq::arm {

struct GripperReading {
  double width = 0;      // m between the fingers
  bool moving = false;
  bool grasped = false;  // stopped on an object before closing fully
};

enum class GripperHealth : uint8_t { Ok, Silent, BadFrame, Disconnected, Fault };

class Gripper {
 public:
  virtual ~Gripper() = default;
  virtual void command(bool close) = 0;
  virtual GripperReading read() const = 0;
  virtual GripperHealth health() const = 0;
  // Why health() is not Ok, in the device's words (a driver's last error), written NUL-terminated
  // into `out`; empty when it cannot say more than health(). Called on the failure path only (a
  // driver may take its lock here).
  virtual void healthDetail(char* out, std::size_t size) const {
    if (size) out[0] = 0;
  }
};

}  // namespace labseq::arm
