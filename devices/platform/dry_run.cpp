#include "platform/dry_run.hpp"

#include <cmath>

namespace labseq::platform {

DryRun::DryRun(const Map& map, SimConfig sim_config, PlatformConfig config)
    : drive_port(bus.open_port()), controller_port(bus.open_port()), sim(map, drive_port, sim_config),
      platform(map, controller_port, sim, config) {}

void DryRun::place(const Pose2& truth, double sigma_xy, double sigma_phi) {
  sim.set_pose(truth);
  platform.set_pose(truth, sigma_xy, sigma_phi);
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

Deviation DryRun::true_deviation() const {
  Deviation d = platform.deviation();
  const Pose2& t = d.target;
  const Pose2& p = sim.truth();
  const double c = std::cos(t.phi), s = std::sin(t.phi);
  d.dx = c * (p.x - t.x) + s * (p.y - t.y);
  d.dy = -s * (p.x - t.x) + c * (p.y - t.y);
  d.dphi = wrap_angle(p.phi - t.phi);
  d.estimate = p;
  return d;
}

}  // namespace labseq::platform
