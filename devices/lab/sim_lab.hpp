#pragma once
// The simulated lab (docs/lab.md): the world the robot works in and every backend the robot sees
// it through. It keeps the truth (where the platform and the devices really are, which tube
// stands where and holds what, lids, rotors, faults) and the simulated clock: the robot's control
// loops tell it each period they run (robot::Clock), and it steps the world's physics in
// lock-step. The robot (robot::Robot) reaches it only through the backends.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "devices/lab/inventory.hpp"
#include "devices/lab/sim_barcode_scanner.hpp"
#include "devices/lab/sim_lab_devices.hpp"
#include "devices/lab/sim_tool_camera.hpp"
#include "devices/robot/clock.hpp"
#include "devices/robot/drivers.hpp"
#include "devices/robot/observer.hpp"
#include "devices/robot/robot.hpp"
#include "devices/robot/sample_tracker.hpp"
#include "runtime/vm/bytecode.hpp"

namespace labseq::arm {
class SimArm;
struct SimWorld;
struct ArmModel;
}  // namespace labseq::arm
namespace labseq::platform {
class CanBus;
class Map;
class SimPlatform;
class VirtualCanBus;
}  // namespace labseq::platform
namespace labseq::vision {
class SimCamera;
struct LabData;
}  // namespace labseq::vision

namespace labseq::lab {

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
  // Per backend, the simulated twin or a driver (the robot file's backends; docs/robot.md). A
  // driver replaces its twin in the robot's backends: the simulated world does not see what that
  // device does. Only with the wall clock's pace (serve, repl: --speed 1).
  robot::BackendChoices backends{};
  std::string robotFile;  // where they were named, for messages
  double centerTolerance = 0.4e-3;
  double centerToleranceAngle = 0.3 * 3.14159265358979 / 180;
  int centerMaxTries = 6;
};

struct SampleRecord {  // what the lab really did with the sample (the simulation's truth)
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

class SimLab final : public robot::Hardware, public robot::Clock, public robot::Observer {
 public:
  explicit SimLab(LabOptions options);
  ~SimLab() override;
  SimLab(const SimLab&) = delete;
  SimLab& operator=(const SimLab&) = delete;

  // robot::Hardware. bringUp builds the world for a program: the devices (with the robot's places,
  // robot::devicePlaces), the tubes from the inventory, the faults, the platform at the charger.
  bool bringUp(const vm::Program& program, std::string& why) override;
  robot::Backends backends() override;
  // The robot's inventory starts from what the lab was stocked from (a tube's index is the same).
  void stock(robot::SampleTracker& tracker) const override;

  // robot::Clock
  double now() const override { return now_; }
  void elapse(robot::Loop loop, double dt) override;
  // robot::Observer: the physics evaluated at the moments a motion starts and ends
  void armMotionBegins(const robot::ArmMotionStart& motion) override;
  void armMotionEnded(bool ok) override;
  void driveBegins(int target, const platform::Path& path) override;
  void driveEnded(bool ok) override;
  void lookBegins(bool model) override;
  void barcodeMissed(bool givingUp) override;

  // The truth, for the report and the tests.
  void settle();  // brings lazily computed device results (a centrifuge run, the CEDEX count) up to now()
  const SampleRecord& sample() const { return sample_; }
  const std::vector<std::string>& events() const { return events_; }  // fault and physics notes
  const std::vector<std::vector<std::pair<double, double>>>& truthTrails() const { return trails_; }  // per drive, when recording
  std::string deviceSummary() const;  // one line per device: its physical state
  // The robot's inventory against the lab: per device its full places, and where they differ.
  std::string inventoryReport(const robot::SampleTracker& tracker) const;
  std::string inventoryOrigin() const;
  bool parked() const;
  bool brakesOn() const;
  bool platformMoving() const;
  Eigen::Vector3d lastTrueDeviation() const;  // the platform's true pose error at its last stop (x, y in m, phi in rad)

  struct Tube;
  struct Place;
  struct Dev;

 private:
  bool buildDevices(const vm::Program& program, std::string& why);
  bool stockTubes(std::string& why);
  bool applyFaults(std::string& why);
  void buildArm();
  void buildPlatform();
  void holdAtStart();
  Eigen::Isometry3d tcp() const;  // the arm's true tool pose
  bool atStation(int dev) const;  // the platform stands at the device's station
  Eigen::Isometry3d trueFrame(int dev) const;
  Eigen::Isometry3d placePose(int dev, int place) const;  // true grip pose in the arm base frame
  std::string where(int dev) const;
  void hookLids(const robot::ArmMotionStart& motion);
  void placeContacts(const robot::ArmMotionStart& motion);
  void closeFingers();
  bool guardArm(const Eigen::Isometry3d& tcp, char* why, std::size_t size);  // behind the arm backend, every period
  bool checkMotion(const Eigen::Isometry3d& tcp, std::string& why);
  void gripperEnded();
  void lidsAndButtonsEnded();
  void samplerAndPipette();
  void updateDocking();
  int visibleDevice(Eigen::Isometry3d& residual) const;
  CameraScene cameraScene();
  ScannerView scannerView() const;
  void note(std::string text);

  LabOptions opt_;
  std::unique_ptr<arm::ArmModel> model_;
  std::unique_ptr<arm::SimWorld> world_;
  std::unique_ptr<arm::SimArm> simArm_;
  std::unique_ptr<platform::Map> map_;
  std::unique_ptr<platform::VirtualCanBus> bus_;
  platform::CanBus* controllerPort_ = nullptr;  // the robot's end of the bus
  std::unique_ptr<platform::SimPlatform> plat_;
  std::unique_ptr<vision::LabData> labData_;
  std::vector<std::unique_ptr<vision::SimCamera>> cameras_;  // per device, the renderer of its labels (null if no layout)
  std::unique_ptr<SimToolCamera> toolCamera_;
  std::unique_ptr<SimBarcodeScanner> scanner_;
  std::unique_ptr<robot::Drivers> drivers_;  // the robot file's, in place of their twins
  SimLabDevices labDevices_;
  std::vector<Dev> devs_;
  std::vector<Tube> tubes_;
  std::mt19937_64 rng_, faultRng_;

  double now_ = 0;
  int station_ = -1;  // the device whose station the platform truly drove to (-1: elsewhere)
  int driveTarget_ = -1;
  double driveStart_ = 0;
  bool driving_ = false;
  int drives_ = 0;
  int heldTube_ = -1;
  // the running arm motion
  bool armMoving_ = false;
  std::string motionKind_;
  double motionStart_ = 0;
  int lidMotion_ = 0;         // +1 opening / -1 closing a hooked lid (device in lidDev_), +-2 sliding the fridge's
  int lidDev_ = -1;
  bool pressing_ = false;     // an fmove against a button
  int pressDev_ = -1;
  double maxForce_ = 0;
  int guardPeriods_ = 0;
  std::string pendingStop_;   // a collision found when the motion started, reported at its first period
  // faults
  int faultCountdown_ = 0;    // fault-specific counter
  bool faultArmed_ = false;
  int obstacleId_ = -1;
  double obstacleUntil_ = 0;
  bool canMuted_ = false;
  int lookStop_ = -1;
  bool lookModel_ = false;

  SampleRecord sample_;
  std::vector<std::string> events_;
  std::vector<std::vector<std::pair<double, double>>> trails_;
  int trailSteps_ = 0;
};

}  // namespace labseq::lab
