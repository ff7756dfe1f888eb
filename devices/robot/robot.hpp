#pragma once
// The one robot (docs/robot.md): the builtins::Robot that the script commands drive, composed of
// the engines (the arm controller, the mobile platform, the vision looks, sample tracking) over
// backend interfaces, real or simulated. It knows the lab only as the scripts and the robot's own
// sensors tell it: it never links the simulated lab (the ctest robot_does_not_link_the_lab). It is
// also the vm::Host that gives position equations the device frames, as the robot believes them.
#include <Eigen/Geometry>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "builtins/robot.hpp"
#include "devices/platform/geometry.hpp"
#include "devices/robot/clock.hpp"
#include "devices/robot/looks.hpp"
#include "devices/robot/observer.hpp"
#include "devices/robot/places.hpp"
#include "devices/robot/sample_tracker.hpp"
#include "runtime/vm/bytecode.hpp"
#include "runtime/vm/vm.hpp"

namespace labseq::arm {
class ArmBackend;
class ArmController;
class ForceTorqueSensor;
class Gripper;
struct ArmModel;
}  // namespace labseq::arm
namespace labseq::platform {
class CanBus;
class LaserScanner;
class Map;
class MobilePlatform;
}  // namespace labseq::platform
namespace labseq::vision {
class Camera;
class VisionEngine;
struct LabData;
}  // namespace labseq::vision

namespace labseq::robot {

class BarcodeScanner;
class LabDevices;

// The backends, each a driver or the simulated lab's.
struct Backends {
  arm::ArmBackend& arm;  // joints and brakes
  arm::ForceTorqueSensor& forceTorque;
  arm::Gripper& gripper;
  platform::CanBus& can;  // the drive and the gyro
  platform::LaserScanner& frontLaser;
  platform::LaserScanner& backLaser;
  vision::Camera& camera;  // at the tool
  BarcodeScanner& barcode;
  LabDevices& labDevices;
  Clock& clock;
  Observer* observer = nullptr;  // optional: told what the robot does
};

// The robot's hardware and the lab it stands in: brought up when the robot binds to a program,
// since the program names the lab's devices. A robot file's drivers connect there; the simulated
// lab builds its world there. It outlives the robot.
class Hardware {
 public:
  virtual ~Hardware() = default;
  // False with why when a backend cannot come up.
  virtual bool bringUp(const vm::Program& program, std::string& why) = 0;
  virtual Backends backends() = 0;  // after bringUp
  // What the lab holds at the start (the inventory the lab was set up from) into the robot's
  // inventory, whose devices and places bind() made.
  virtual void stock(SampleTracker& inventory) const = 0;
};

struct RobotConfig {
  std::string mapFile = "scripts/lab.map";
  std::string modelDir = "scripts/models";
  double armDt = 0.001;          // s per arm control period
  double platformDt = 0.01;      // s per platform control period
  double chunk = 2.0;            // s of the robot's time one poll() may run at most
  double obstacleTimeout = 300;  // s the platform waits for an obstacle (a person) before it gives up
  bool record = false;           // keep the tool's and the estimate's trajectories for a report
  std::string snapshotDir;       // if set: every vision look is kept there as a PNG
  double centerTolerance = 0.4e-3;
  double centerToleranceAngle = 0.3 * 3.14159265358979 / 180;
  int centerMaxTries = 6;
  double startSigmaXy = 0.01, startSigmaPhi = 0.005;  // how well the robot knows its start at the charger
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

struct DriveRecord {  // one drive of the platform, as the robot saw it
  double start = 0, end = 0;
  std::string target;
  std::vector<std::pair<double, double>> path;      // planned
  std::vector<std::pair<double, double>> estimate;  // every 100 ms when recording
  double dx = 0, dy = 0, dphi = 0;                   // reported deviation at the station
};

struct ScanRecord {  // a barcode read by the scanner
  double time = 0;
  std::string device, tube;
  std::string content;  // what the tube held by the robot's inventory: "supernatant", "sample", "" (empty), ...
  int tries = 0;
};

struct OperatorMessage {  // a script's `message` text, for the report
  double time = 0;
  std::string text;
};

class Robot final : public builtins::Robot, public vm::Host {
 public:
  Robot(Hardware& hardware, RobotConfig config);
  ~Robot() override;
  Robot(const Robot&) = delete;
  Robot& operator=(const Robot&) = delete;

  // Binds to a program's devices: reads the map and the models, checks the stations against the
  // map, the device frames against the `<device>_<frame>` transforms and the colors against the
  // models, brings the hardware up and builds the engines over it; the robot stands at the
  // charger, its inventory stocked by the hardware. False with why.
  bool bind(const vm::Program& program, std::string& why) override;
  // The robot's inventory (sample tracking), and its journal record as it was stocked at bind().
  const SampleTracker& inventory() const { return tracker_; }
  const std::string& inventoryAtStart() const { return inventoryStart_; }
  // Applies what the devices reported since the last call to the inventory (done after every arm
  // motion; a loop that lets time pass without one, as at the end of a dry run, calls it).
  void readDeviceReports();

  // builtins::Robot
  builtins::Sensed sense() const override;
  bool nextNotice(builtins::Notice& out) override;
  std::string inventoryJson() const override { return tracker_.json(); }
  uint64_t inventoryRevision() const override { return tracker_.revision(); }
  ActionStatus armStart(vm::ErrorText& err) override;
  ActionStatus armStop(vm::ErrorText& err) override;
  ActionStatus beginApproach(const Eigen::Isometry3d& target, vm::ErrorText& err) override;
  ActionStatus beginRetreat(const Eigen::Isometry3d& from, vm::ErrorText& err) override;
  ActionStatus beginMove(const Eigen::Isometry3d& target, bool jointSpace, vm::ErrorText& err) override;
  ActionStatus beginCircle(const Eigen::Isometry3d& start, const Eigen::Isometry3d& via, const Eigen::Isometry3d& end, vm::ErrorText& err) override;
  ActionStatus beginForceMove(const Eigen::Isometry3d& target, const ForceSpec* ctrl, const ForceSpec* abort, vm::ErrorText& err) override;
  ActionStatus beginGripper(bool close, vm::ErrorText& err) override;
  ActionStatus pushSpeed(double scale, vm::ErrorText& err) override;
  ActionStatus popSpeed(vm::ErrorText& err) override;
  Eigen::Isometry3d toolPose() const override;
  ActionStatus lookForRegion(uint32_t color, builtins::Displacement& out, vm::ErrorText& err) override;
  ActionStatus lookForModel(uint32_t device, builtins::Displacement& out, vm::ErrorText& err) override;
  ActionStatus lookForSlot(uint32_t device, bool full, builtins::Displacement& out, vm::ErrorText& err) override;
  double centerTolerance() const override { return cfg_.centerTolerance; }
  double centerToleranceAngle() const override { return cfg_.centerToleranceAngle; }
  int centerMaxTries() const override { return cfg_.centerMaxTries; }
  ActionStatus beginDriveTo(uint32_t device, vm::ErrorText& err) override;
  ActionStatus beginDriveForward(double distance, vm::ErrorText& err) override;
  ActionStatus beginWait(double seconds, vm::ErrorText& err) override;
  ActionStatus beginReadBarcode(uint32_t device, vm::ErrorText& err) override;
  void message(std::string_view text) override;
  ActionStatus poll(vm::ErrorText& err) override;
  void halt() override;

  // vm::Host: the device's frame in the arm base frame, from the reported platform pose.
  Eigen::Isometry3d deviceFrame(uint32_t device) override;

  // Blocks while the running action waits for a worker thread (an arm plan, a look), which takes
  // none of the robot's time: a loop on simulated time sleeps instead of spinning against it.
  void awaitWorkers() const;

  // What the robot knows, for the report and the tests.
  double time() const;
  bool parked() const;
  bool brakesOn() const;
  int station() const { return station_; }  // the device the platform stopped at, -1 elsewhere
  const std::string& deviceName(int dev) const { return devs_[dev].name; }
  const std::string& deviceKind(int dev) const { return devs_[dev].kind; }
  std::size_t deviceCount() const { return devs_.size(); }
  const std::vector<PlaceSpec>& places(int dev) const { return devs_[dev].places; }
  const vision::LabData& labData() const { return *labData_; }
  const platform::Map& map() const { return *map_; }
  const platform::MobilePlatform& platform() const { return *platform_; }
  const platform::Pose2& startPose() const { return start_; }  // where it started (the charger)
  const std::vector<std::string>& messages() const { return messages_; }  // "[  12.34 s] text"
  const std::vector<OperatorMessage>& operatorMessages() const { return operatorMessages_; }
  const std::vector<ScanRecord>& scans() const { return scans_; }
  const std::vector<std::string>& events() const { return events_; }  // the robot's own notes
  const std::vector<ArmMotionRecord>& armMotions() const { return armLog_; }
  const std::vector<DriveRecord>& drives() const { return driveLog_; }
  const std::vector<Snapshot>& snapshots() const;
  double minJointMargin() const;   // rad, the smallest joint-limit margin over all motions so far
  double parkJointMargin() const;  // rad, the park pose's margin to the nearest joint limit
  int parkJoint() const;           // and that joint (1-based)

 private:
  struct Dev {
    std::string name, kind, model;
    bool hasStation = false;
    platform::Pose2 station;
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    std::vector<vm::DeviceFrameDef> frames;
    std::vector<PlaceSpec> places;
    bool seen = false;  // the camera measured where it is since the platform stopped here
    Eigen::Isometry3d seenFrame = Eigen::Isometry3d::Identity();  // that frame, in the arm base frame
    const Eigen::Isometry3d* frame(std::string_view n) const;
  };
  // Planning and a look run on worker threads and take none of the robot's time: poll() collects them.
  enum class Act : uint8_t { None, Planning, Arm, Platform, Wait, Barcode, Look };
  bool bindDevices(const vm::Program& program, std::string& why);
  bool bindVision(const vm::Program& program, std::string& why);
  ActionStatus requestArm(const char* what, const Eigen::Isometry3d& target, bool guarded, const Result<>& requested, vm::ErrorText& err);
  ActionStatus pollPlanning(double until, vm::ErrorText& err);
  void startArm(const char* what);
  ActionStatus stepArm(double until, vm::ErrorText& err);
  ActionStatus armEnded(vm::ErrorText& err);
  ActionStatus stepPlatform(double until, vm::ErrorText& err);
  ActionStatus stepBarcode(double until, vm::ErrorText& err);
  ActionStatus startLook(bool model, ActionStatus begun);
  ActionStatus finishLook(vm::ErrorText& err);
  ActionStatus beginDrive(const std::string& target, int device, const Result<>& started, vm::ErrorText& err);
  bool sameStation(int a, int b) const;
  bool docked() const;
  Eigen::Isometry3d believedFrame(int dev) const;
  bool trackInventory(vm::ErrorText& err);
  std::string where(int dev) const;
  void note(std::string text);

  Hardware& hardware_;
  std::unique_ptr<Backends> hw_;  // after bind
  RobotConfig cfg_;
  const vm::Program* prog_ = nullptr;
  std::unique_ptr<arm::ArmModel> model_;
  std::unique_ptr<arm::ArmController> ctrl_;
  std::unique_ptr<platform::Map> map_;
  std::unique_ptr<platform::MobilePlatform> platform_;
  std::unique_ptr<vision::LabData> labData_;
  std::unique_ptr<vision::VisionEngine> vision_;
  std::unique_ptr<Looks> looks_;  // after vision_: joined before it goes
  SampleTracker tracker_;
  std::string inventoryStart_;
  std::vector<Dev> devs_;
  platform::Pose2 start_;

  Act act_ = Act::None;
  double waitUntil_ = 0;
  int driveTarget_ = -1;       // the device of the running drive, -1 for forward
  int station_ = -1;           // where the platform last stopped (a device index), -1 elsewhere
  Eigen::Isometry3d reported_ = Eigen::Isometry3d::Identity();  // the platform's pose (world) as last reported
  const char* planKind_ = "";  // the motion being planned (Act::Planning)
  Eigen::Isometry3d planTarget_ = Eigen::Isometry3d::Identity();
  bool planGuarded_ = false;
  std::string motionKind_;
  double lastTcpSample_ = 0;
  int driveSamples_ = 0;
  // barcode reading: the tube held in the window, turned between reads
  int barcodeDev_ = -1, barcodeTries_ = 0;
  bool barcodeTurning_ = false;
  Eigen::Isometry3d barcodeStart_ = Eigen::Isometry3d::Identity();
  // the look in flight (Act::Look): a model look tells where its device is
  bool lookModel_ = false;
  int lookDev_ = -1;
  builtins::Displacement* lookOut_ = nullptr;

  std::vector<std::string> messages_, events_;
  std::deque<std::string> notices_;  // for the operator, at once (nextNotice)
  std::vector<ArmMotionRecord> armLog_;
  std::vector<DriveRecord> driveLog_;
  std::vector<OperatorMessage> operatorMessages_;
  std::vector<ScanRecord> scans_;
};

}  // namespace labseq::robot
