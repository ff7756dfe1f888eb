#include "devices/platform/can_protocol.hpp"
#include "devices/platform/dry_run.hpp"
#include "devices/platform/socket_can.hpp"
#include "devices/platform/virtual_can.hpp"

#include <doctest/doctest.h>

using namespace labseq::platform;
using labseq::ActionStatus;
using labseq::Result;

TEST_CASE("CAN frame layout round-trips with the documented scaling") {
  const CanFrame cmd = can::driveCommand(3.14159, -2.5);
  CHECK(cmd.id == 0x101);
  CHECK(cmd.dlc == 8);
  CHECK(cmd.data[0] == 0x2F);  // 314159 = 0x0004CB2F, little-endian
  CHECK(cmd.data[1] == 0xCB);
  double r = 0, l = 0;
  REQUIRE(can::decodeWheels(cmd, can::kDriveCommand, r, l));
  CHECK(r == doctest::Approx(3.14159).epsilon(1e-9));
  CHECK(l == doctest::Approx(-2.5).epsilon(1e-9));
  CHECK_FALSE(can::decodeWheels(cmd, can::kOdometry, r, l));
  double rate = 0;
  const CanFrame g = can::gyro(-0.123456, 7);
  CHECK(g.dlc == 5);
  CHECK(g.data[4] == 7);
  REQUIRE(can::decodeGyro(g, rate));
  CHECK(rate == doctest::Approx(-0.123456).epsilon(1e-9));
}

TEST_CASE("virtual CAN delivers to the other ports and can lose a node") {
  VirtualCanBus bus(4);
  auto& a = bus.openPort();
  auto& b = bus.openPort();
  auto& c = bus.openPort();
  CHECK(a.send(can::gyro(1.0, 0)));
  CanFrame f;
  CHECK_FALSE(a.receive(f));
  CHECK(b.receive(f));
  CHECK(f.id == can::kGyro);
  CHECK(c.receive(f));
  bus.mute(can::kGyro, true);
  a.send(can::gyro(1.0, 1));
  CHECK_FALSE(b.receive(f));
  CHECK(bus.framesDropped() == 1);
  for (int i = 0; i < 5; ++i) a.send(can::odometry(0, 0));
  CHECK_FALSE(a.send(can::odometry(0, 0)));  // queues of b and c (4 frames) are full
}

TEST_CASE("SocketCAN opens can0 or reports why not") {
  if (!SocketCan::kernelHasAfCan()) {
    auto bus = SocketCan::open("can0");
    REQUIRE_FALSE(bus.ok());
    CHECK(bus.error().message.find("no AF_CAN in this kernel") == 0);
    MESSAGE("SKIPPED: no AF_CAN in this kernel");
    return;
  }
  auto bus = SocketCan::open("can0");
  if (!bus.ok()) {
    CHECK(bus.error().message.find("no CAN interface 'can0'") == 0);
    MESSAGE("SKIPPED: AF_CAN present but no can0 interface: " << bus.error().message);
    return;
  }
  CanFrame f;
  CHECK((*bus)->send(can::driveStop(0)));
  (*bus)->receive(f);  // non-blocking: must return whether or not a frame is waiting
}

TEST_CASE("a missing odometry frame is a fault that stops the platform") {
  auto map = Map::load("scripts/lab.map");
  REQUIRE(map.ok());
  DryRun dr(*map);
  dr.place(map->station("charger")->pose);
  for (int i = 0; i < 10; ++i) dr.step(0.01);
  REQUIRE(dr.platform.startMove("centrifuge").ok());
  for (int i = 0; i < 300; ++i) REQUIRE(dr.step(0.01) == ActionStatus::Running);
  CHECK(std::abs(dr.sim.wheelSpeedRight()) > 1.0);  // driving
  dr.bus.mute(can::kOdometry, true);
  ActionStatus st = ActionStatus::Running;
  int steps = 0;
  while (st == ActionStatus::Running && steps < 100) {
    st = dr.step(0.01);
    ++steps;
  }
  CHECK(st == ActionStatus::Failed);
  CHECK(steps <= 7);  // 50 ms timeout at 100 Hz
  CHECK(std::string(dr.platform.failure()).find("no odometry frame (id 0x181)") != std::string::npos);
  for (int i = 0; i < 50; ++i) dr.step(0.01);
  CHECK(dr.sim.wheelSpeedRight() == 0.0);
  CHECK(dr.sim.wheelSpeedLeft() == 0.0);
  // While the node is silent nothing may start.
  const Result<> again = dr.platform.startMove("fridge");
  REQUIRE_FALSE(again.ok());
  CHECK(again.error().message.find("CAN fault") == 0);
  dr.bus.mute(can::kOdometry, false);
  dr.step(0.01);
  CHECK(dr.platform.startMove("fridge").ok());
}

TEST_CASE("the drive stops by itself when the controller goes silent") {
  auto map = Map::load("scripts/lab.map");
  REQUIRE(map.ok());
  DryRun dr(*map);
  dr.place(map->station("charger")->pose);
  dr.step(0.01);
  REQUIRE(dr.platform.startMove("centrifuge").ok());
  for (int i = 0; i < 200; ++i) dr.step(0.01);
  for (int i = 0; i < 80; ++i) dr.sim.step(0.01);  // controller crashed: no commands
  CHECK(dr.sim.driveStoppedByWatchdog());
  CHECK(dr.sim.wheelSpeedRight() == 0.0);
}
