// The one robot (devices/robot/robot.hpp) on a test bench that is not the simulated lab: the
// engines' own twins (an arm on an empty table, a platform on a virtual CAN bus in the lab map), a
// scripted barcode scanner and lab devices, and a clock the test owns. The robot learns only what
// these backends say: the charger's contacts, the scanner's answers, a device's report.
#include <doctest/doctest.h>

#include <numbers>
#include <string>
#include <vector>

#include "devices/arm/kinematics.hpp"
#include "devices/arm/pa10_model.hpp"
#include "devices/arm/sim_backend.hpp"
#include "devices/platform/map.hpp"
#include "devices/platform/mobile_platform.hpp"
#include "devices/platform/sim.hpp"
#include "devices/platform/virtual_can.hpp"
#include "devices/robot/barcode_scanner.hpp"
#include "devices/robot/lab_devices.hpp"
#include "devices/robot/robot.hpp"
#include "devices/vision/camera.hpp"

using namespace labseq;

namespace {

constexpr double kPi = std::numbers::pi;

// The clock of the bench: counts the periods of each loop and steps the platform twin in the
// platform's periods, as a simulated world does.
struct BenchClock final : robot::Clock {
  double t = 0;
  int arm = 0, platform = 0, idle = 0;
  platform::SimPlatform* plat = nullptr;
  double now() const override { return t; }
  void elapse(robot::Loop loop, double dt) override {
    t += dt;
    if (loop == robot::Loop::Arm) ++arm;
    if (loop == robot::Loop::Idle) ++idle;
    if (loop == robot::Loop::Platform) {
      ++platform;
      plat->step(dt);
    }
  }
};

struct NoCamera final : vision::Camera {
  Result<> grab(vision::YuvFrame&) override { return Error{ErrorCode::Fault, "the bench has no camera"}; }
};

// Answers each trigger with the next of a script of answers, after `delay` s of the bench's clock.
struct ScriptedScanner final : robot::BarcodeScanner {
  const BenchClock& clock;
  std::vector<Read> answers;
  std::string code = "BC777001";
  double delay = 0.25, due = -1;
  int triggers = 0;
  explicit ScriptedScanner(const BenchClock& c) : clock(c) {}
  void trigger() override {
    ++triggers;
    due = clock.t + delay;
  }
  Read poll(char* out, std::size_t size) override {
    if (due < 0) return Read::NoRead;
    if (clock.t + 1e-9 < due) return Read::Pending;
    due = -1;
    const Read r = answers.empty() ? Read::Code : answers.front();
    if (!answers.empty()) answers.erase(answers.begin());
    if (r == Read::Code) std::snprintf(out, size, "%s", code.c_str());
    return r;
  }
  void healthDetail(char* buf, std::size_t size) const override { std::snprintf(buf, size, "no answer on the serial line for 2 s"); }
};

struct ScriptedDevices final : robot::LabDevices {
  std::vector<robot::DeviceReport> reports;
  bool contacts = true;
  bool nextReport(robot::DeviceReport& out) override {
    if (reports.empty()) return false;
    out = reports.front();
    reports.erase(reports.begin());
    return true;
  }
  bool charging() const override { return contacts; }
};

struct Told final : robot::Observer {
  std::vector<std::string> said;
  void armMotionBegins(const robot::ArmMotionStart& m) override { said.push_back("arm " + std::string(m.kind)); }
  void armMotionEnded(bool ok) override { said.push_back(ok ? "arm ok" : "arm stopped"); }
  void driveBegins(int target, const platform::Path&) override { said.push_back("drive " + std::to_string(target)); }
  void driveEnded(bool ok) override { said.push_back(ok ? "drive ok" : "drive stopped"); }
  void barcodeMissed(bool givingUp) override { said.push_back(givingUp ? "barcode gave up" : "barcode missed"); }
};

vm::Device device(std::string name, std::string kind, double x, double y, double phi) {
  vm::Device d;
  d.name = std::move(name);
  d.hasStation = true;
  d.station[0] = x;
  d.station[1] = y;
  d.station[2] = phi;
  d.properties = {{"kind", std::move(kind)}};
  return d;
}

// The bench: what a robot engineer wires up before the robot goes into the lab.
struct Bench final : robot::Hardware {
  arm::ArmModel model = arm::pa10Model();
  arm::SimWorld table;
  arm::SimArm arm{model, table, model.park};
  platform::Map map = *platform::Map::load("scripts/lab.map");
  platform::VirtualCanBus bus;
  platform::CanBus& drivePort = bus.openPort();
  platform::CanBus& robotPort = bus.openPort();
  platform::SimPlatform plat{map, drivePort};
  BenchClock clock;
  NoCamera camera;
  ScriptedScanner scanner{clock};
  ScriptedDevices devices;
  Told told;
  bool tubeInGripper = false;
  vm::Program program;
  robot::Robot robot{*this, config()};

  static robot::RobotConfig config() {
    robot::RobotConfig c;
    c.chunk = 0.5;
    return c;
  }

  Bench() {
    clock.plat = &plat;
    plat.setPose({0.85, 1.10, kPi});  // at the charger's station
    program.devices.push_back(device("charger", "charger", 0.85, 1.10, kPi));
    vm::Device scan = device("scanner", "scanner", 6.75, 2.20, 0);
    scan.frames.push_back({"window", Eigen::Isometry3d::Identity()});
    program.devices.push_back(scan);
  }

  bool bringUp(const vm::Program&, std::string&) override { return true; }
  robot::Backends backends() override {
    return {arm, arm.forceTorque(), arm.gripper(), robotPort, plat.scanner(0), plat.scanner(1), camera, scanner, devices, clock, &told};
  }
  void stock(robot::SampleTracker& inventory) const override {
    const int tube = inventory.addTube({"BC777001", false, true, "supernatant"});
    if (tubeInGripper) inventory.stockGripper(tube);
  }

  // A tube between the parked arm's fingers, closed on it.
  void holdTube() {
    tubeInGripper = true;
    const Eigen::Vector3d at = arm::forward(model, model.park).translation();
    table.addObject(at, 0.017);
    arm.gripper().command(true);
    for (int i = 0; i < 10000 && (i == 0 || arm.gripper().read().moving); ++i) arm.gripper().advance(0.001, at);
  }

  ActionStatus run(ActionStatus begun, vm::ErrorText& err, int maxPolls = 2000) {
    ActionStatus s = begun;
    for (int i = 0; i < maxPolls && s == ActionStatus::Running; ++i) {
      robot.awaitWorkers();
      s = robot.poll(err);
    }
    return s;
  }
};

}  // namespace

TEST_CASE("the robot binds over any hardware: it starts at the charger and knows it is docked only by the contacts") {
  Bench b;
  std::string why;
  REQUIRE_MESSAGE(b.robot.bind(b.program, why), why);
  CHECK(b.robot.station() == 0);
  CHECK(b.robot.sense().dockedAtCharger == std::optional<bool>(true));
  CHECK(b.robot.sense().gripperHolds == std::optional<std::string>(""));
  vm::ErrorText err;
  CHECK(b.robot.beginDriveTo(1, err) == ActionStatus::Failed);
  CHECK(std::string(err.view()) == "mobile move scanner: the platform is docked at charger (back off with mobile forward first)");
  b.devices.contacts = false;
  CHECK(b.robot.sense().dockedAtCharger == std::optional<bool>(false));
  CHECK(b.clock.platform == 0);  // nothing moved
}

TEST_CASE("a drive runs the platform's loop on the robot's clock, and a charger whose contacts stay open fails the return") {
  Bench b;
  std::string why;
  REQUIRE_MESSAGE(b.robot.bind(b.program, why), why);
  b.devices.contacts = false;  // backing off opens them, and they will not close again
  vm::ErrorText err;
  REQUIRE(b.run(b.robot.beginDriveForward(-0.3, err), err) == ActionStatus::Succeeded);
  CHECK(b.clock.platform > 50);  // 10 ms periods, each one step of the platform twin
  CHECK(b.plat.truth().x == doctest::Approx(0.85 + 0.3).epsilon(0.02));
  CHECK(std::abs(b.robot.platform().pose().x - b.plat.truth().x) < 0.02);
  CHECK(b.robot.station() == -1);
  REQUIRE(b.robot.drives().size() == 1);
  CHECK(b.robot.drives()[0].target == "forward -0.30 m");

  const ActionStatus back = b.run(b.robot.beginDriveTo(0, err), err);
  CHECK(back == ActionStatus::Failed);
  CHECK_MESSAGE(std::string(err.view()).find("mobile move charger: the charging contacts did not close") == 0, std::string(err.view()));
  CHECK(b.told.said == std::vector<std::string>{"drive -1", "drive ok", "drive 0", "drive ok"});
}

TEST_CASE("readbarcode triggers the scanner backend, turns the tube after every no-read and takes the code it answers") {
  Bench b;
  b.holdTube();
  std::string why;
  REQUIRE_MESSAGE(b.robot.bind(b.program, why), why);
  CHECK(b.robot.sense().gripperHolds == std::optional<std::string>("nunc"));
  vm::ErrorText err;
  REQUIRE(b.robot.armStart(err) == ActionStatus::Succeeded);
  using Read = robot::BarcodeScanner::Read;
  b.scanner.answers = {Read::NoRead, Read::NoRead, Read::Code};
  REQUIRE_MESSAGE(b.run(b.robot.beginReadBarcode(1, err), err) == ActionStatus::Succeeded, std::string(err.view()));
  CHECK(b.scanner.triggers == 3);
  REQUIRE(b.robot.scans().size() == 1);
  CHECK(b.robot.scans()[0].tube == "BC777001");
  CHECK(b.robot.scans()[0].tries == 3);
  CHECK(b.robot.scans()[0].content == "supernatant");  // what the robot's inventory says the held tube holds
  CHECK(b.told.said == std::vector<std::string>{"barcode missed", "arm move", "arm ok", "barcode missed", "arm move", "arm ok"});
  CHECK(b.clock.idle >= 3 * 25);  // each read waits 0.25 s for its answer, in 10 ms periods
  CHECK(b.clock.arm > 0);         // the turns ran the arm's loop

  b.scanner.answers = {Read::Fault};
  CHECK(b.run(b.robot.beginReadBarcode(1, err), err) == ActionStatus::Failed);
  CHECK(std::string(err.view()) == "readbarcode scanner: the scanner fails: no answer on the serial line for 2 s");
}

TEST_CASE("what a device reports of the held tube reaches the robot's inventory, and a halted drive stops and says so") {
  Bench b;
  b.holdTube();
  std::string why;
  REQUIRE_MESSAGE(b.robot.bind(b.program, why), why);
  robot::DeviceReport r;
  r.device = 1;
  r.tube = robot::DeviceReport::Tube::InGripper;
  std::snprintf(r.contents, sizeof r.contents, "spun");
  b.devices.reports.push_back(r);
  b.robot.readDeviceReports();
  CHECK(b.robot.inventory().tube(b.robot.inventory().held()).contents == "spun");
  CHECK(b.robot.inventoryJson().find("\"spun\"") != std::string::npos);

  vm::ErrorText err;
  b.devices.contacts = false;
  REQUIRE(b.robot.beginDriveForward(-1.0, err) == ActionStatus::Running);
  REQUIRE(b.robot.poll(err) == ActionStatus::Running);  // 0.5 s of the drive
  b.robot.halt();
  CHECK_FALSE(b.robot.platform().wheelsTurning());
  CHECK(b.robot.brakesOn());
  CHECK(b.told.said.back() == "drive stopped");
  CHECK(b.robot.poll(err) == ActionStatus::Succeeded);  // nothing runs
}
