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
  uint8_t ctrlMask = 0;                 // bit i: axis i is force controlled
  std::array<double, 6> setpoint{};      // N or Nm, for the controlled axes
  uint8_t abortMask = 0;                // bit i: |wrench_i| > limit[i] stops the motion
  std::array<double, 6> limit{};         // N or Nm, absolute
  double forceNormLimit = 0;           // `f`: |(fx, fy, fz)| limit, 0 = none
  double torqueNormLimit = 0;          // `t`: |(tx, ty, tz)| limit, 0 = none

  void control(ForceAxis a, double value) {
    ctrlMask = static_cast<uint8_t>(ctrlMask | (1u << a));
    setpoint[a] = value;
  }
  void abortAt(ForceAxis a, double value) {
    abortMask = static_cast<uint8_t>(abortMask | (1u << a));
    limit[a] = value;
  }
  bool controlled(int a) const { return (ctrlMask >> a) & 1u; }
  bool aborts(int a) const { return (abortMask >> a) & 1u; }
};

}  // namespace labseq::arm
