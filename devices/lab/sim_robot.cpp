#include "devices/lab/sim_robot.hpp"

#include <algorithm>

#include "devices/platform/mobile_platform.hpp"

namespace labseq::lab {

robot::RobotConfig SimRobot::robotConfig(const LabOptions& o) {
  robot::RobotConfig c;
  c.mapFile = o.mapFile;
  c.modelDir = o.modelDir;
  c.armDt = o.armDt;
  c.platformDt = o.platformDt;
  c.chunk = o.chunk;
  c.obstacleTimeout = o.obstacleTimeout;
  c.record = o.record;
  c.snapshotDir = o.snapshotDir;
  c.centerTolerance = o.centerTolerance;
  c.centerToleranceAngle = o.centerToleranceAngle;
  c.centerMaxTries = o.centerMaxTries;
  return c;
}

SimRobot::SimRobot(LabOptions options) : lab_(options), robot_(lab_, robotConfig(options)) {}

void SimRobot::settle() {
  lab_.settle();
  robot_.readDeviceReports();
}

SampleRecord SimRobot::sample() const {
  SampleRecord s = lab_.sample();
  if (!robot_.scans().empty()) {
    s.supernatantTube = robot_.scans().back().tube;
    s.barcodeRead = true;
  }
  return s;
}

// Both logs carry "[%8.2f s] " in front: fixed width, so the text orders them by time.
std::vector<std::string> SimRobot::events() const {
  std::vector<std::string> all = lab_.events();
  all.insert(all.end(), robot_.events().begin(), robot_.events().end());
  std::stable_sort(all.begin(), all.end(), [](const std::string& a, const std::string& b) { return a.compare(0, 12, b, 0, 12) < 0; });
  return all;
}

std::vector<PlatformRecord> SimRobot::drives() const {
  std::vector<PlatformRecord> out;
  const auto& trails = lab_.truthTrails();
  for (std::size_t i = 0; i < robot_.drives().size(); ++i) {
    const robot::DriveRecord& d = robot_.drives()[i];
    out.push_back({d.start, d.end, d.target, d.path, i < trails.size() ? trails[i] : std::vector<std::pair<double, double>>{}, d.estimate, d.dx, d.dy, d.dphi});
  }
  return out;
}

const platform::Planner& SimRobot::planner() const { return robot_.platform().planner(); }

}  // namespace labseq::lab
