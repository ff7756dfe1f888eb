#pragma once
// The simulated lab (docs/lab.md): a builtins::Robot over the arm, platform and vision engines on
// SIMULATED time, plus the lab's devices with their physical state and checks. It is also the
// vm::Host that gives position equations the device frames.
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "builtins/robot.hpp"
#include "devices/common/result.hpp"
#include "devices/lab/inventory.hpp"
#include "devices/lab/sim_barcode_scanner.hpp"
#include "devices/lab/sim_lab_devices.hpp"
#include "devices/lab/sim_tool_camera.hpp"
#include "devices/robot/looks.hpp"
#include "devices/robot/sample_tracker.hpp"
#include "runtime/vm/bytecode.hpp"
#include "runtime/vm/vm.hpp"

namespace labseq::arm {
class ArmController;
class Gripper;
class SimArm;
struct SimWorld;
struct ArmModel;
}  // namespace labseq::arm
namespace labseq::platform {
class DryRun;
class Map;
struct Pose2;
}  // namespace labseq::platform
namespace labseq::vision {
class VisionEngine;
class SimCamera;
struct LabData;
}  // namespace labseq::vision

namespace labseq::lab {

using vm::ErrorText;

// Faults a dry run can inject (labseq dryrun --fault KIND --seed N).
enum class FaultKind : uint8_t {
  None,
  BarcodeUnreadable,  // the scanner fails the first n reads (n from the seed: 1..12)
  Obstacle,           // a person stands on the platform's path for a while (5..40 s)
  DeviceMoved,        // a device was moved by hand: up to 1 cm and 5 deg
  ModelNotFound,      // the labels of a device are covered: the camera finds no model
  ForceLimit,         // something is in the way of a force-guarded move
  LidStuck,           // the centrifuge lid does not open
  CanTimeout,         // the drive's odometry frames stop arriving during a drive
  TubeDropped,        // the held tube slips out of the gripper during a move
};
const char* faultName(FaultKind k);
bool parseFault(const std::string& name, FaultKind& out);

struct HandDisplacement {  // a device moved by hand, in its own frame (on the bench plane)
  std::string device;
  double dx = 0, dy = 0, dtheta = 0;
  double raised = 0;             // m towards the camera (standing on something)
  double tiltX = 0, tiltY = 0;   // rad about the device's own x and y axes (a shim under one side)
};

struct LabOptions {
  std::string mapFile = "scripts/lab.map";
  std::string modelDir = "scripts/models";
  uint64_t seed = 1;             // sensor noise of the platform, arm and camera
  FaultKind fault = FaultKind::None;
  uint64_t faultSeed = 1;
  std::vector<HandDisplacement> moved;
  std::optional<Inventory> inventory;  // what the lab holds at the start; none: the built-in lab (docs/lab.md)
  std::optional<InventoryTube> held;   // a tube in the gripper at the start (a restart from the journal's record); the arm starts parked holding it
  double armDt = 0.001;          // s per arm control step
  double platformDt = 0.01;      // s per platform control step
  double chunk = 2.0;            // s of simulated time one poll() may advance at most
  double obstacleTimeout = 300;  // s the platform waits for an obstacle (a person) before it gives up
  bool record = false;           // keep trajectories for a report
  std::string snapshotDir;       // if set: every vision look is saved there as a PNG
  double centerTolerance = 0.4e-3;
  double centerToleranceAngle = 0.3 * 3.14159265358979 / 180;
  int centerMaxTries = 6;
};

struct SampleRecord {
  std::string sampleTube;       // the nunc tube filled at the sampler
  bool sampled = false;
  double spunSeconds = 0;       // centrifuge run of the sample tube
  std::string cedexTube;
  bool counted = false;
  double cellCount = 0;         // cells per ml
  double viability = 0;         // percent
  std::string supernatantTube;  // barcode read by the scanner
  bool barcodeRead = false;
  std::string fridgePlace;      // e.g. "fridge slot2"
};

// One arm motion as planned and run, for the report and the reach-margin statistics.
struct ArmMotionRecord {
  double start = 0, end = 0;
  std::string kind;
  std::string device;             // the station's device
  bool planned = true;            // false for the gripper: no path, no margin of its own
  double jointMargin = 0;         // rad, closest distance to a joint limit along the path (planned motions)
  int joint = 0;                  // 1-based, the joint where that is
  bool atPark = false;            // that closest point is the park pose (an approach from it, a retreat to it)
  double minManipulability = 0;
  std::vector<Eigen::Vector3d> tcp;  // sampled every 20 ms when recording
};

struct PlatformRecord {
  double start = 0, end = 0;
  std::string target;
  std::vector<std::pair<double, double>> path;      // planned
  std::vector<std::pair<double, double>> truth, estimate;
  double dx = 0, dy = 0, dphi = 0;                   // reported deviation
};

// The robot's vision looks, kept for the report (devices/robot/looks.hpp).
using robot::Snapshot;
using robot::SnapshotRegion;

struct ScanRecord {  // a barcode read by a scanner
  double time = 0;
  std::string device, tube;
  std::string content;  // what the tube held when read: "supernatant", "sample", "" (empty), ...
  int tries = 0;
};

struct OperatorMessage {  // a script's `message` text, for the report
  double time = 0;
  std::string text;
};

class SimRobot final : public builtins::Robot, public vm::Host {
 public:
  explicit SimRobot(LabOptions options = {});
  ~SimRobot() override;

  // Binds to a program's devices: reads the map and models, checks stations against the map and the
  // device frames against the `<device>_<frame>` transforms, stocks the lab. False with why.
  bool bind(const vm::Program& program, std::string& why) override;

  // builtins::Robot
  builtins::Sensed sense() const override;
  bool nextNotice(builtins::Notice& out) override;
  ActionStatus armStart(ErrorText& err) override;
  ActionStatus armStop(ErrorText& err) override;
  ActionStatus beginApproach(const Eigen::Isometry3d& target, ErrorText& err) override;
  ActionStatus beginRetreat(const Eigen::Isometry3d& from, ErrorText& err) override;
  ActionStatus beginMove(const Eigen::Isometry3d& target, bool jointSpace, ErrorText& err) override;
  ActionStatus beginCircle(const Eigen::Isometry3d& start, const Eigen::Isometry3d& via, const Eigen::Isometry3d& end, ErrorText& err) override;
  ActionStatus beginForceMove(const Eigen::Isometry3d& target, const ForceSpec* ctrl, const ForceSpec* abort, ErrorText& err) override;
  ActionStatus beginGripper(bool close, ErrorText& err) override;
  ActionStatus pushSpeed(double scale, ErrorText& err) override;
  ActionStatus popSpeed(ErrorText& err) override;
  Eigen::Isometry3d toolPose() const override;
  ActionStatus lookForRegion(uint32_t color, builtins::Displacement& out, ErrorText& err) override;
  ActionStatus lookForModel(uint32_t device, builtins::Displacement& out, ErrorText& err) override;
  ActionStatus lookForSlot(uint32_t device, bool full, builtins::Displacement& out, ErrorText& err) override;
  double centerTolerance() const override { return opt_.centerTolerance; }
  double centerToleranceAngle() const override { return opt_.centerToleranceAngle; }
  int centerMaxTries() const override { return opt_.centerMaxTries; }
  ActionStatus beginDriveTo(uint32_t device, ErrorText& err) override;
  ActionStatus beginDriveForward(double distance, ErrorText& err) override;
  ActionStatus beginWait(double seconds, ErrorText& err) override;
  ActionStatus beginReadBarcode(uint32_t device, ErrorText& err) override;
  void message(std::string_view text) override;
  ActionStatus poll(ErrorText& err) override;
  void halt() override;

  // vm::Host
  Eigen::Isometry3d deviceFrame(uint32_t device) override;

  // Queries
  double time() const { return now_; }  // simulated seconds since the start
  const SampleRecord& sample() const { return sample_; }
  void settle();  // brings lazily computed device results (the CEDEX count) up to now()
  // Blocks while the running action waits for a worker thread (an arm plan, a look), which takes
  // no simulated time: the dry run's loop sleeps instead of spinning against the worker.
  void awaitWorkers() const;
  const std::vector<std::string>& messages() const { return messages_; }  // "[  12.34 s] text"
  const std::vector<OperatorMessage>& operatorMessages() const { return operatorMessages_; }
  const std::vector<ScanRecord>& scans() const { return scans_; }
  const std::vector<std::string>& events() const { return events_; }  // fault and recovery notes
  const std::vector<ArmMotionRecord>& armMotions() const { return armLog_; }
  const std::vector<PlatformRecord>& drives() const { return driveLog_; }
  const std::vector<Snapshot>& snapshots() const;
  std::string deviceSummary() const;  // one line per device: its physical state
  // The robot's inventory as a journal record: {"inventory": <inventory file>, "gripper": tube or null}.
  std::string inventoryJson() const override;
  const std::string& inventoryAtStart() const { return inventoryStart_; }
  uint64_t inventoryRevision() const override { return tracker_.revision(); }  // counts its changes
  // The inventory against the simulated lab: per device its full places, and where they differ.
  std::string inventoryReport() const;
  std::string inventoryOrigin() const;
  const platform::Map& map() const;
  const platform::DryRun& platformSim() const;
  // The arm's smallest joint-limit margin (rad) over all motions so far.
  double minJointMargin() const;
  // The park pose's margin (rad) to the nearest joint limit, and that joint (1-based).
  double parkJointMargin() const;
  int parkJoint() const;
  // The true pose error of the platform at its last stop (x, y in m, phi in rad).
  Eigen::Vector3d lastTrueDeviation() const;
  bool parked() const;
  bool brakesOn() const;
  bool platformMoving() const;

  struct Tube;
  struct Place;
  struct Dev;

 private:
  // Planning and Look run on worker threads (the arm's planner, the vision look) and take no
  // simulated time of their own: poll() collects them.
  enum class Act : uint8_t { None, Planning, Arm, Platform, Wait, Barcode, Look };
  ActionStatus requestArm(const char* what, const Result<>& requested, ErrorText& err);
  ActionStatus pollPlanning(double until, ErrorText& err);
  ActionStatus startArm(const char* what, const Result<>& planned, ErrorText& err);
  ActionStatus startLook(ActionStatus begun);
  ActionStatus finishLook(ErrorText& err);
  ActionStatus failNow(ErrorText& err);
  ActionStatus armFinished(bool ok, ErrorText& err);
  ActionStatus stepArm(double until, ErrorText& err);
  ActionStatus stepPlatform(double until, ErrorText& err);
  ActionStatus stepBarcode(double until, ErrorText& err);
  bool guardArm(const Eigen::Isometry3d& tcp, char* why, std::size_t size);  // behind the arm backend, every period
  bool checkMotion(const Eigen::Isometry3d& tcp, std::string& why);  // physical checks while the arm moves
  void afterMotion();
  int atStation() const;                  // device the platform stands at, or -1
  bool sameStation(int a, int b) const;
  Eigen::Isometry3d trueFrame(int dev) const;
  Eigen::Isometry3d placePose(int dev, int place) const;  // true grip pose in the arm base frame
  int visibleDevice(Eigen::Isometry3d& residual) const;
  CameraScene cameraScene();
  std::string where(int dev) const;
  void forgetMeasured();
  const arm::Gripper& gripper() const;  // the gripper backend (its reading, never the held tube)
  robot::LabDevices& labDevices();      // the lab devices backend (their reports)
  void readDeviceReports();
  Eigen::Isometry3d believedFrame(int dev) const;
  void startTracking();
  void trackInventory(const std::string& kind);
  ScannerView scannerView() const;
  void noteBarcodeView(const char* what);
  void note(std::string text);

  LabOptions opt_;
  const vm::Program* prog_ = nullptr;
  std::unique_ptr<arm::ArmModel> model_;
  std::unique_ptr<arm::SimWorld> world_;
  std::unique_ptr<arm::SimArm> simArm_;
  std::unique_ptr<arm::ArmController> ctrl_;
  std::unique_ptr<platform::Map> map_;
  std::unique_ptr<platform::DryRun> plat_;
  std::unique_ptr<vision::LabData> labData_;
  std::unique_ptr<vision::VisionEngine> vision_;
  std::vector<std::unique_ptr<vision::SimCamera>> cameras_;  // per device, the renderer of its labels (null if no layout)
  std::unique_ptr<SimToolCamera> toolCamera_;  // the camera backend: the robot side sees only vision::Camera
  std::unique_ptr<robot::Looks> looks_;  // after vision_ and the cameras: joined before they go
  std::unique_ptr<SimBarcodeScanner> scanner_;  // the barcode backend: the robot side sees only robot::BarcodeScanner
  SimLabDevices labDevices_;      // the lab's physics posts, the robot's side reads robot::LabDevices
  robot::SampleTracker tracker_;  // the robot's inventory (sample tracking): never the simulation's truth
  std::vector<Dev> devs_;
  std::vector<Tube> tubes_;
  std::mt19937_64 rng_, faultRng_;

  double now_ = 0;
  Act act_ = Act::None;
  double actEnd_ = 0;
  std::string pendingFailure_;
  int stationDev_ = -1;  // where the platform last stopped (a device index), -1 elsewhere
  Eigen::Isometry3d reported_ = Eigen::Isometry3d::Identity(), truth_ = Eigen::Isometry3d::Identity();  // platform poses (world)
  int heldTube_ = -1;
  std::string inventoryStart_;
  // the running arm motion
  std::string motionKind_;
  const char* planKind_ = "";  // the motion being planned (Act::Planning)
  int lidMotion_ = 0;         // +1 opening / -1 closing a hooked lid (device in lidDev_)
  int lidDev_ = -1;
  bool pressing_ = false;     // an fmove against a button
  int pressDev_ = -1;
  double maxForce_ = 0;
  int guardPeriods_ = 0;
  double lastTcpSample_ = 0;
  // barcode reading: the tube held in the window, turned between reads
  int barcodeDev_ = -1, barcodeTries_ = 0, barcodePhase_ = 0;
  Eigen::Isometry3d barcodeStart_ = Eigen::Isometry3d::Identity();
  // faults
  int faultCountdown_ = 0;    // fault-specific counter
  bool faultArmed_ = false;
  int obstacleId_ = -1;
  double obstacleUntil_ = 0;
  bool canMuted_ = false;
  int lookStop_ = -1;
  // the look in flight (Act::Look): a model look tells where its device is
  bool lookModel_ = false;
  int lookDev_ = -1;
  builtins::Displacement* lookOut_ = nullptr;

  SampleRecord sample_;
  std::vector<std::string> messages_, events_;
  std::deque<std::string> notices_;  // for the operator, at once (nextNotice)
  std::vector<ArmMotionRecord> armLog_;
  std::vector<PlatformRecord> driveLog_;
  std::vector<OperatorMessage> operatorMessages_;
  std::vector<ScanRecord> scans_;
};

}  // namespace labseq::lab
