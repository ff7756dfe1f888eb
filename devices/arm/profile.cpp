#include "arm/profile.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::arm {

Trapezoid Trapezoid::make(double vmax, double amax) {
  Trapezoid p;
  p.a = amax;
  if (vmax * vmax / amax >= 1.0) {  // cannot reach vmax over a unit distance: triangle
    p.v = std::sqrt(amax);
    p.t_acc = p.v / amax;
    p.t_flat = 0;
  } else {
    p.v = vmax;
    p.t_acc = vmax / amax;
    p.t_flat = (1.0 - vmax * p.t_acc) / vmax;
  }
  p.duration = 2 * p.t_acc + p.t_flat;
  return p;
}

double Trapezoid::pos(double t) const {
  if (t <= 0) return 0;
  if (t >= duration) return 1;
  if (t < t_acc) return 0.5 * a * t * t;
  const double s_acc = 0.5 * a * t_acc * t_acc;
  if (t < t_acc + t_flat) return s_acc + v * (t - t_acc);
  const double td = duration - t;
  return 1.0 - 0.5 * a * td * td;
}

double Trapezoid::vel(double t) const {
  if (t <= 0 || t >= duration) return 0;
  if (t < t_acc) return a * t;
  if (t < t_acc + t_flat) return v;
  return a * (duration - t);
}

}  // namespace labseq::arm
