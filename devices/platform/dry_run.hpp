// A complete simulated platform for tests and dry runs: the simulated drive and gyro talk to the
// controller over a virtual CAN bus, the simulated scanners feed its EKF.
#pragma once

#include "platform/mobile_platform.hpp"
#include "platform/sim.hpp"
#include "platform/virtual_can.hpp"

#include <vector>

namespace labseq::platform {

class DryRun {
 public:
  explicit DryRun(const Map& map, SimConfig sim = {}, PlatformConfig config = {});

  // Puts the simulated platform at truth and initializes the estimate there with sigma_xy noise.
  void place(const Pose2& truth, double sigma_xy = 0.01, double sigma_phi = 0.005);
  // One control period: world first, then the controller.
  ActionStatus step(double dt);
  // Steps until the action ends (or timeout s); optionally records the trajectories.
  ActionStatus run(double dt, double timeout, std::vector<Pose2>* truth = nullptr,
                   std::vector<Pose2>* estimate = nullptr);
  // The true pose relative to the last target, in the target's frame (what the arm will meet).
  Deviation true_deviation() const;

  VirtualCanBus bus;
  VirtualCanBus::Port& drive_port;
  VirtualCanBus::Port& controller_port;
  SimPlatform sim;
  MobilePlatform platform;
};

}  // namespace labseq::platform
