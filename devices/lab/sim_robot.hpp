#pragma once
// The built-in simulated lab with the one robot in it (docs/lab.md): a lab::SimLab (the world and
// every backend) and the robot::Robot over them. The host drives robot(); the dry run's report and
// the tests read what the robot did beside what really happened.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "devices/lab/sim_lab.hpp"
#include "devices/robot/robot.hpp"

namespace labseq::platform {
class Planner;
}

namespace labseq::lab {

using robot::ArmMotionRecord;
using robot::OperatorMessage;
using robot::ScanRecord;
using robot::Snapshot;
using robot::SnapshotRegion;

struct PlatformRecord {  // one drive: the robot's record and the true trajectory
  double start = 0, end = 0;
  std::string target;
  std::vector<std::pair<double, double>> path;      // planned
  std::vector<std::pair<double, double>> truth, estimate;
  double dx = 0, dy = 0, dphi = 0;                   // reported deviation
};

class SimRobot {
 public:
  explicit SimRobot(LabOptions options = {});

  // What the host drives: the robot (builtins::Robot) and its device frames (vm::Host).
  robot::Robot& robot() { return robot_; }
  SimLab& lab() { return lab_; }

  double time() const { return lab_.now(); }  // simulated seconds since the start
  // Brings lazily computed device results (the CEDEX count) up to now() and the robot's inventory
  // up to what the devices reported.
  void settle();
  void awaitWorkers() const { robot_.awaitWorkers(); }
  // What really happened to the sample, with the barcode the robot read.
  SampleRecord sample() const;
  const std::vector<std::string>& messages() const { return robot_.messages(); }  // "[  12.34 s] text"
  const std::vector<OperatorMessage>& operatorMessages() const { return robot_.operatorMessages(); }
  const std::vector<ScanRecord>& scans() const { return robot_.scans(); }
  std::vector<std::string> events() const;  // the lab's and the robot's notes, in time order
  const std::vector<ArmMotionRecord>& armMotions() const { return robot_.armMotions(); }
  std::vector<PlatformRecord> drives() const;
  const std::vector<Snapshot>& snapshots() const { return robot_.snapshots(); }
  std::string deviceSummary() const { return lab_.deviceSummary(); }
  std::string inventoryJson() const { return robot_.inventoryJson(); }
  const std::string& inventoryAtStart() const { return robot_.inventoryAtStart(); }
  uint64_t inventoryRevision() const { return robot_.inventoryRevision(); }
  // The robot's inventory against the simulated lab: per device its full places, and where they differ.
  std::string inventoryReport() const { return lab_.inventoryReport(robot_.inventory()); }
  std::string inventoryOrigin() const { return lab_.inventoryOrigin(); }
  const platform::Map& map() const { return robot_.map(); }
  const platform::Planner& planner() const;
  double minJointMargin() const { return robot_.minJointMargin(); }
  double parkJointMargin() const { return robot_.parkJointMargin(); }
  int parkJoint() const { return robot_.parkJoint(); }
  Eigen::Vector3d lastTrueDeviation() const { return lab_.lastTrueDeviation(); }
  bool parked() const { return lab_.parked(); }
  bool brakesOn() const { return lab_.brakesOn(); }
  bool platformMoving() const { return lab_.platformMoving(); }

 private:
  static robot::RobotConfig robotConfig(const LabOptions& o);
  SimLab lab_;
  robot::Robot robot_;
};

}  // namespace labseq::lab
