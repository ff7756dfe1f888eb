#pragma once
// Trapezoidal velocity profile over a path parameter s in [0, 1] (triangular when the path is
// too short to reach the top speed).
namespace labseq::arm {

struct Trapezoid {
  double v = 0;         // top speed (1/s)
  double a = 0;         // acceleration = deceleration (1/s^2)
  double tAcc = 0;     // duration of the acceleration phase
  double tFlat = 0;    // duration of the constant-speed phase
  double duration = 0;  // total

  // vmax, amax > 0 in path units (s per second, s per second^2).
  static Trapezoid make(double vmax, double amax);
  double pos(double t) const;
  double vel(double t) const;
};

}  // namespace labseq::arm
