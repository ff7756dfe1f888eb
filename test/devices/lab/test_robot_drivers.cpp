// A robot file's drivers in the robot's backends (devices/robot/drivers.hpp, docs/robot.md): each
// named driver takes its twin's place when the robot binds, the twins stay where none is named,
// and a driver that cannot start stops the start with the robot file, the backend and why.
#include <doctest/doctest.h>

#include <string>

#include "devices/arm/ati_netft.hpp"
#include "devices/arm/modbus_gripper.hpp"
#include "devices/arm/sim_backend.hpp"
#include "devices/lab/world.hpp"
#include "devices/platform/sick_lms.hpp"
#include "devices/platform/sim_scanner.hpp"

using namespace labseq;

namespace {

void name(lab::LabOptions& lo, robot::Backend b, std::string driver, std::string address) {
  lo.backends[static_cast<std::size_t>(b)] = {std::move(driver), std::move(address)};
  lo.robotFile = "bench.json";
}

}  // namespace

TEST_CASE("the drivers a robot file names replace their twins in the robot's backends; the others stay simulated") {
  lab::LabOptions lo;
  // Nothing answers at these ports: a driver starts anyway and connects in the background (its
  // health says it is silent), as a device switched on after the robot does.
  name(lo, robot::Backend::ForceTorque, "ati-netft", "127.0.0.1:9");
  name(lo, robot::Backend::Gripper, "modbus-tcp", "127.0.0.1:9");
  name(lo, robot::Backend::Lasers, "sick-lms", "127.0.0.1:9,127.0.0.1:10");
  lab::World w(lo);
  std::string why;
  REQUIRE_MESSAGE(w.load(why), why);
  const robot::Backends b = w.robot().lab().backends();
  CHECK(dynamic_cast<arm::AtiNetFt*>(&b.forceTorque) != nullptr);
  CHECK(dynamic_cast<arm::ModbusGripper*>(&b.gripper) != nullptr);
  CHECK(dynamic_cast<platform::SickLms*>(&b.frontLaser) != nullptr);
  CHECK(dynamic_cast<platform::SickLms*>(&b.backLaser) != nullptr);
  CHECK(&b.frontLaser != &b.backLaser);
  CHECK(dynamic_cast<arm::SimArm*>(&b.arm) != nullptr);  // no arm driver: the twin
  CHECK(w.robot().lab().backends().labDevices.charging());  // the simulated lab's charger
}

TEST_CASE("a driver that cannot start stops the robot's start, naming the robot file, the backend, the driver and why") {
  struct Case {
    robot::Backend backend;
    const char* driver;
    const char* address;
    const char* said;
  };
  const Case cases[] = {
      {robot::Backend::Drive, "socketcan", "labseqnocan0", "robot file bench.json: backend 'drive': socketcan at labseqnocan0: "},
      {robot::Backend::Lasers, "sick-lms", "127.0.0.1:2111",
       "robot file bench.json: backend 'lasers': sick-lms at 127.0.0.1:2111: name both scanners, the front one first: FRONT-HOST[:PORT],BACK-HOST[:PORT]"},
      {robot::Backend::ForceTorque, "ati-netft", "127.0.0.1:99999", "robot file bench.json: backend 'forcetorque': ati-netft at 127.0.0.1:99999: write the address as host or host:port"},
      {robot::Backend::Cameras, "v4l2", "video0", "robot file bench.json: backend 'cameras': v4l2 at video0: write the address as /dev/videoN or /dev/v4l/by-id/NAME"},
      {robot::Backend::Lasers, "sick-lms", "10.0.0.1,10.0.0.2,10.0.0.3",
       "robot file bench.json: backend 'lasers': sick-lms at 10.0.0.1,10.0.0.2,10.0.0.3: name both scanners, the front one first"},
      {robot::Backend::Gripper, "modbus-tcp", "[fe80::1:502", "robot file bench.json: backend 'gripper': modbus-tcp at [fe80::1:502: write the address as host or host:port"},
  };
  for (const Case& c : cases) {
    lab::LabOptions lo;
    name(lo, c.backend, c.driver, c.address);
    lab::World w(lo);
    std::string why;
    INFO(c.driver);
    CHECK_FALSE(w.load(why));
    CHECK_MESSAGE(why.find(c.said) != std::string::npos, why);
  }
}
