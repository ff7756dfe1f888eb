#pragma once
// What the controller needs from an arm's joints: positions, commands and brakes. The wrist
// force/torque sensor (force_torque.hpp) and the gripper (gripper.hpp) are backends of their own,
// so that each can be simulated or a driver. Implementations: SimArm (sim_backend.hpp); the real
// PA-10 over ARCNET is out of scope (docs/arm.md says how to put another 7-DOF arm here).
// Every call is made from the control step and must not block or allocate.
#include <cstddef>

#include "devices/arm/types.hpp"

namespace labseq::arm {

class ArmBackend {
 public:
  virtual ~ArmBackend() = default;
  virtual void readJoints(Joints& q) = 0;
  // Position command with velocity feed-forward (rad, rad/s), for the next control period.
  virtual void commandJoints(const Joints& q, const Joints& qd) = 0;
  virtual void setBrakes(bool engaged) = 0;
  virtual bool brakesEngaged() const = 0;
  // End of one control period of length dt: the simulation integrates, hardware flushes the bus.
  virtual void endPeriod(double dt) = 0;
  // A protective stop the arm made on its own in the period just ended (a collision its joints
  // felt, a servo fault): true once, with why NUL-terminated into why[0..size). The controller
  // stops the action that runs and fails it with that reason.
  virtual bool protectiveStop(char* why, std::size_t size) = 0;
};

}  // namespace labseq::arm
