#include "devices/platform/dry_run.hpp"

#include <cmath>

namespace labseq::platform {

DryRun::DryRun(const Map& map, SimConfig simConfig, PlatformConfig config)
    : drivePort(bus.openPort()), controllerPort(bus.openPort()), sim(map, drivePort, simConfig),
      platform(map, controllerPort, sim.scanner(0), sim.scanner(1), config) {}

void DryRun::place(const Pose2& truth, double sigmaXy, double sigmaPhi) {
  sim.setPose(truth);
  platform.setPose(truth, sigmaXy, sigmaPhi);
}

ActionStatus DryRun::step(double dt) {
  sim.step(dt);
  return platform.step(dt);
}

ActionStatus DryRun::run(double dt, double timeout, std::vector<Pose2>* truth, std::vector<Pose2>* estimate) {
  ActionStatus st = ActionStatus::Running;
  for (double t = 0; t < timeout && st == ActionStatus::Running; t += dt) {
    st = step(dt);
    if (truth) truth->push_back(sim.truth());
    if (estimate) estimate->push_back(platform.pose());
  }
  return st;
}

Deviation DryRun::trueDeviation() const {
  Deviation d = platform.deviation();
  const Pose2& t = d.target;
  const Pose2& p = sim.truth();
  const double c = std::cos(t.phi), s = std::sin(t.phi);
  d.dx = c * (p.x - t.x) + s * (p.y - t.y);
  d.dy = -s * (p.x - t.x) + c * (p.y - t.y);
  d.dphi = wrapAngle(p.phi - t.phi);
  d.estimate = p;
  return d;
}

}  // namespace labseq::platform
