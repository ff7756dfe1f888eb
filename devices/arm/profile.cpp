#include "devices/arm/profile.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::arm {

Trapezoid Trapezoid::make(double vmax, double amax) {
  Trapezoid p;
  p.a = amax;
  if (vmax * vmax / amax >= 1.0) {  // cannot reach vmax over a unit distance: triangle
    p.v = std::sqrt(amax);
    p.tAcc = p.v / amax;
    p.tFlat = 0;
  } else {
    p.v = vmax;
    p.tAcc = vmax / amax;
    p.tFlat = (1.0 - vmax * p.tAcc) / vmax;
  }
  p.duration = 2 * p.tAcc + p.tFlat;
  return p;
}

double Trapezoid::pos(double t) const {
  if (t <= 0) return 0;
  if (t >= duration) return 1;
  if (t < tAcc) return 0.5 * a * t * t;
  const double sAcc = 0.5 * a * tAcc * tAcc;
  if (t < tAcc + tFlat) return sAcc + v * (t - tAcc);
  const double td = duration - t;
  return 1.0 - 0.5 * a * td * td;
}

double Trapezoid::vel(double t) const {
  if (t <= 0 || t >= duration) return 0;
  if (t < tAcc) return a * t;
  if (t < tAcc + tFlat) return v;
  return a * (duration - t);
}

}  // namespace labseq::arm
