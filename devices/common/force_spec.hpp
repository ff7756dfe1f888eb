#pragma once
// The force part of `fmove [CTRL,fz=-5N,tx=0Nm] [ABORT,fz=15N,f=30N,t=2Nm] <poseq>`: the compiler
// fills one ForceSpec per clause (lang/compiler.cpp), the arm controller runs the two combined.
// Axes are in the TOOL frame; index 0..5 = fx fy fz tx ty tz. The measured wrench is the one the
// environment exerts on the tool (pressing the tool onto a surface in front of it, along +z, reads
// fz < 0; so CTRL,fz=-5N presses with 5 N).
#include <array>
#include <cstdint>

namespace labseq {

enum ForceAxis : uint8_t { kFx = 0, kFy, kFz, kTx, kTy, kTz };

struct ForceSpec {
  uint8_t ctrlMask = 0;                  // bit i: axis i is force controlled
  std::array<double, 6> setpoint{};      // N or Nm, for the controlled axes
  uint8_t abortMask = 0;                 // bit i: |wrench_i| > limit[i] stops the motion
  std::array<double, 6> limit{};         // N or Nm, absolute
  double forceNormLimit = 0;             // `f`: |(fx, fy, fz)| limit, 0 = none
  double torqueNormLimit = 0;            // `t`: |(tx, ty, tz)| limit, 0 = none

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

  // The spec of an fmove: the control part of its CTRL clause and the limits of its ABORT clause
  // (either may be absent).
  static ForceSpec combine(const ForceSpec* ctrl, const ForceSpec* abort) {
    ForceSpec f;
    if (ctrl) {
      f.ctrlMask = ctrl->ctrlMask;
      f.setpoint = ctrl->setpoint;
    }
    if (abort) {
      f.abortMask = abort->abortMask;
      f.limit = abort->limit;
      f.forceNormLimit = abort->forceNormLimit;
      f.torqueNormLimit = abort->torqueNormLimit;
    }
    return f;
  }
};

}  // namespace labseq
