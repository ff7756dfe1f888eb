#pragma once
// The drivers a robot file names (docs/robot.md, "The robot file"), started when the robot's
// hardware comes up. Each replaces its backend's simulated twin in the robot's backends. The
// network drivers resolve and connect in the background, so a device that does not answer (or a
// host name that does not resolve) shows in its health, and the engine using it stops safely with
// the driver's words; an address that cannot be used at all (malformed, no CAN in this kernel, no
// such video device) is refused here.
#include <array>
#include <memory>

#include "devices/common/result.hpp"
#include "devices/robot/robot.hpp"
#include "devices/robot/robot_file.hpp"

namespace labseq::robot {

using BackendChoices = std::array<BackendChoice, kBackendCount>;

bool anyDriver(const BackendChoices& choices);
std::string describeDrivers(const BackendChoices& choices);  // "forcetorque: ati-netft at 192.168.1.20, ..."

class Drivers {
 public:
  // Starts every driver the choices name. An error names the backend, the driver, its address and why.
  static Result<std::unique_ptr<Drivers>> start(const BackendChoices& choices);
  ~Drivers();
  Drivers(const Drivers&) = delete;
  Drivers& operator=(const Drivers&) = delete;

  // The backends with each started driver in place of its twin.
  Backends over(const Backends& twins) const;

 private:
  Drivers();
  std::unique_ptr<arm::ForceTorqueSensor> forceTorque_;
  std::unique_ptr<arm::Gripper> gripper_;
  std::unique_ptr<vision::Camera> camera_;
  std::unique_ptr<platform::LaserScanner> front_, back_;
  std::unique_ptr<platform::CanBus> drive_;
};

}  // namespace labseq::robot
