#pragma once
// The robot's time (docs/robot.md, "Time"). The robot runs its control loops inside poll(): every
// period it steps the engine of the running action, then tells its clock that the period has
// passed. The simulated lab is such a clock: it advances simulated time and steps the physics of
// that loop (the platform's drive, gyro and scanners) in lock-step with the robot, as fast as the
// CPU allows. A real robot's clock is the wall clock, which waits for the next period instead.
#include <cstdint>

namespace labseq::robot {

enum class Loop : uint8_t {
  Arm,       // one arm control period (the arm's backend advanced itself in the controller's step)
  Platform,  // one platform control period: the drive, the gyro and the scanners run
  Idle,      // waiting for a device's answer (the barcode scanner): nothing of the robot moves
};

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now() const = 0;                 // s since the robot started
  virtual void elapse(Loop loop, double dt) = 0;  // one period of `loop` (dt s) has passed
};

}  // namespace labseq::robot
