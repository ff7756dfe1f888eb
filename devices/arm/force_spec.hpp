#pragma once
// The force part of `fmove [CTRL,fz=-5N,tx=0Nm] [ABORT,fz=15N,f=30N,t=2Nm] <poseq>`, as the
// script compiler fills it. Axes are in the TOOL frame; index 0..5 = fx fy fz tx ty tz.
// The measured wrench is the one the environment exerts on the tool (pressing the tool onto a
// surface in front of it, along +z, reads fz < 0; so CTRL,fz=-5N presses with 5 N).
#include <array>
#include <cstdint>

namespace labseq::arm {

enum ForceAxis : uint8_t { kFx = 0, kFy, kFz, kTx, kTy, kTz };

struct ForceSpec {
  uint8_t ctrl_mask = 0;                 // bit i: axis i is force controlled
  std::array<double, 6> setpoint{};      // N or Nm, for the controlled axes
  uint8_t abort_mask = 0;                // bit i: |wrench_i| > limit[i] stops the motion
  std::array<double, 6> limit{};         // N or Nm, absolute
  double force_norm_limit = 0;           // `f`: |(fx, fy, fz)| limit, 0 = none
  double torque_norm_limit = 0;          // `t`: |(tx, ty, tz)| limit, 0 = none

  void control(ForceAxis a, double value) {
    ctrl_mask = static_cast<uint8_t>(ctrl_mask | (1u << a));
    setpoint[a] = value;
  }
  void abort_at(ForceAxis a, double value) {
    abort_mask = static_cast<uint8_t>(abort_mask | (1u << a));
    limit[a] = value;
  }
  bool controlled(int a) const { return (ctrl_mask >> a) & 1u; }
  bool aborts(int a) const { return (abort_mask >> a) & 1u; }
};

}  // namespace labseq::arm
