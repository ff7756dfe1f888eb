#pragma once
// The simulated lab's devices behind robot::LabDevices: the lab's physics (devices/lab/sim_lab)
// posts what a device did to a tube, the robot's side reads it through the interface only.
#include <atomic>
#include <string_view>

#include "devices/common/spsc_ring.hpp"
#include "devices/robot/lab_devices.hpp"

namespace labseq::lab {

class SimLabDevices final : public robot::LabDevices {
 public:
  static constexpr std::size_t kCapacity = 64;  // reports between two drains (a motion makes at most a few)

  // What a device did to the tube the robot holds, or to the tube at one of its places. False if
  // the queue is full (the robot has not read the last 64 reports).
  bool reportHeld(int device, std::string_view contents);
  bool reportAtPlace(int device, int place, std::string_view contents);

  bool nextReport(robot::DeviceReport& out) override { return queue_.pop(out); }
  // The charger's contacts: the lab's physics closes them while the platform stands docked.
  void setCharging(bool closed) { charging_.store(closed, std::memory_order_release); }
  bool charging() const override { return charging_.load(std::memory_order_acquire); }

 private:
  bool post(robot::DeviceReport r, std::string_view contents);
  SpscRing<robot::DeviceReport, kCapacity> queue_;
  std::atomic<bool> charging_{false};
};

}  // namespace labseq::lab
