// A complete simulated platform for tests and dry runs: the simulated drive and gyro talk to the
// controller over a virtual CAN bus, the simulated scanners hand it raw scans.
#pragma once

#include "devices/platform/mobile_platform.hpp"
#include "devices/platform/sim.hpp"
#include "devices/platform/virtual_can.hpp"

#include <vector>

namespace labseq::platform {

class DryRun {
 public:
  explicit DryRun(const Map& map, SimConfig sim = {}, PlatformConfig config = {});

  // Puts the simulated platform at truth and initializes the estimate there with sigma_xy noise.
  void place(const Pose2& truth, double sigmaXy = 0.01, double sigmaPhi = 0.005);
  // One control period: world first, then the controller.
  ActionStatus step(double dt);
  // Steps until the action ends (or timeout s); optionally records the trajectories.
  ActionStatus run(double dt, double timeout, std::vector<Pose2>* truth = nullptr,
                   std::vector<Pose2>* estimate = nullptr);
  // The true pose relative to the last target, in the target's frame (what the arm will meet).
  Deviation trueDeviation() const;

  VirtualCanBus bus;
  VirtualCanBus::Port& drivePort;
  VirtualCanBus::Port& controllerPort;
  SimPlatform sim;
  MobilePlatform platform;
};

}  // namespace labseq::platform
