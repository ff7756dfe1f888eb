#pragma once
// What the controller needs from an arm: joints, brakes, the wrist force/torque sensor and the
// gripper. Implementations: SimArm (sim_backend.hpp); the real PA-10 over ARCNET is out of scope.
// Every call is made from the control step and must not block or allocate.
#include "devices/arm/types.hpp"

namespace labseq::arm {

struct GripperState {
  double width = 0;     // m between the fingers
  bool moving = false;
  bool grasped = false;  // closed on an object (stopped before closing fully)
};

class ArmBackend {
 public:
  virtual ~ArmBackend() = default;
  virtual void readJoints(Joints& q) = 0;
  // Position command with velocity feed-forward (rad, rad/s), for the next control period.
  virtual void commandJoints(const Joints& q, const Joints& qd) = 0;
  virtual void setBrakes(bool engaged) = 0;
  virtual bool brakesEngaged() const = 0;
  // Raw (not tared) wrench the environment exerts on the tool, at the TCP, in the TOOL frame.
  virtual void readWrench(Vector6& w) = 0;
  virtual void commandGripper(bool close) = 0;
  virtual GripperState readGripper() const = 0;
  // End of one control period of length dt: the simulation integrates, hardware flushes the bus.
  virtual void endPeriod(double dt) = 0;
};

}  // namespace labseq::arm
