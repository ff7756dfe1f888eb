// The gripper as the arm controller sees it. Implementations: the simulated gripper and a
// Modbus (RTU or TCP) driver via libmodbus. Commands are asynchronous: poll read() for the result.
#pragma once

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
};

}  // namespace labseq::arm
