// The Modbus gripper driver against a Modbus TCP server in this process (libmodbus:
// modbus_mapping_new_start_address / modbus_receive / modbus_reply) that behaves as the Robotiq
// 2F-85/2F-140 instruction manual, section 4 "Control", describes: the robot output registers at
// 0x03E8 (4.3: ACTION REQUEST rACT/rGTO, POSITION REQUEST, SPEED, FORCE), the robot input
// registers at 0x07D0 (4.4: GRIPPER STATUS gACT/gGTO/gSTA/gOBJ, FAULT STATUS gFLT, POSITION
// REQUEST ECHO, POSITION, CURRENT), the activation sequence (rACT 0 then 1; gSTA 1 then 3).
#include <doctest/doctest.h>

#include <modbus.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "devices/arm/modbus_gripper.hpp"
#include "test/devices/drivers/wait.hpp"

using namespace labseq;
using namespace labseq::arm;
using labseq::test::waitFor;

namespace {

// The gripper: a libmodbus server whose registers move as a 2F-85's would.
class RobotiqResponder {
 public:
  RobotiqResponder() {
    ctx_ = modbus_new_tcp("127.0.0.1", 0);
    REQUIRE(ctx_);
    map_ = modbus_mapping_new_start_address(0, 0, 0, 0, robotiq::kOutputRegister,
                                            robotiq::kInputRegister + robotiq::kRegisters - robotiq::kOutputRegister, 0, 0);
    REQUIRE(map_);
    listen_ = modbus_tcp_listen(ctx_, 2);
    REQUIRE(listen_ >= 0);
    sockaddr_in addr{};
    socklen_t len = sizeof addr;
    ::getsockname(listen_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~RobotiqResponder() {
    stop_ = true;
    thread_.join();
    if (client_ >= 0) ::close(client_);
    ::close(listen_);
    modbus_mapping_free(map_);
    modbus_free(ctx_);
  }
  uint16_t port() const { return port_; }

  std::atomic<bool> silent{false};      // receive, never answer
  std::atomic<bool> badReplies{false};  // answer with a wrong transaction id while set
  std::atomic<bool> dropClient{false};
  std::atomic<uint8_t> fault{0};        // gFLT to report
  std::atomic<int> objectAt{150};       // closing stops on an object at this position (256: none)
  std::atomic<int> connections{0};
  std::atomic<int> activations{0};      // rACT rising edges seen
  std::atomic<int> lastRequest{-1};     // rPR of the last go-to
  std::atomic<bool> resetActivation{false};  // the gripper loses power: gACT back to 0

 private:
  uint16_t& reg(int address) { return map_->tab_registers[address - robotiq::kOutputRegister]; }

  void run() {
    uint8_t query[MODBUS_TCP_MAX_ADU_LENGTH];
    while (!stop_) {
      pollfd fds[2] = {{listen_, POLLIN, 0}, {client_, POLLIN, 0}};
      ::poll(fds, client_ >= 0 ? 2 : 1, 2);
      if (fds[0].revents & POLLIN) {
        int s = listen_;
        const int fd = modbus_tcp_accept(ctx_, &s);
        if (fd >= 0) {
          if (client_ >= 0) ::close(client_);
          client_ = fd;
          ++connections;
        }
      }
      if (dropClient.exchange(false) && client_ >= 0) {
        ::close(client_);
        client_ = -1;
      }
      step();
      if (client_ < 0 || !(fds[1].revents & POLLIN)) continue;
      modbus_set_socket(ctx_, client_);
      const int n = modbus_receive(ctx_, query);
      if (n <= 0) {
        ::close(client_);
        client_ = -1;
        continue;
      }
      if (silent) continue;
      if (badReplies) {
        // A reply for another transaction: MBAP with the transaction id off by one.
        uint8_t reply[15] = {query[0], static_cast<uint8_t>(query[1] + 1), 0, 0, 0, 9, query[6], 0x03, 6};
        (void)!::send(client_, reply, sizeof reply, MSG_NOSIGNAL);
        continue;
      }
      const bool write = query[7] == 0x10;
      modbus_reply(ctx_, query, n, map_);
      if (write) onWrite();
    }
  }

  // After the robot writes the output registers.
  void onWrite() {
    const uint8_t action = reg(robotiq::kOutputRegister) >> 8;
    if ((action & robotiq::kActivate) && !activated_) {
      ++activations;
      activating_ = 5;  // gSTA 1 for five steps, then 3
    }
    activated_ = action & robotiq::kActivate;
    if (!activated_) state_ = 0;
    if (activated_ && (action & robotiq::kGoTo)) {
      target_ = reg(robotiq::kOutputRegister + 1) & 0xFF;
      lastRequest = target_;
      goTo_ = true;
      object_ = 0;
    }
  }

  // The gripper's motion: 10 counts per step towards the request, stopping on the object.
  void step() {
    if (resetActivation.exchange(false)) {
      activated_ = false;
      state_ = 0;
      goTo_ = false;
    }
    if (activated_ && activating_ > 0 && --activating_ == 0) state_ = 3;
    else if (activated_ && activating_ > 0) state_ = 1;
    if (goTo_ && object_ == 0 && state_ == 3) {
      if (position_ < target_) {
        position_ = std::min(target_, position_ + 10);
        if (position_ >= objectAt) {
          position_ = objectAt;
          object_ = 2;
        }
      } else {
        position_ = std::max(target_, position_ - 10);
      }
      if (object_ == 0 && position_ == target_) object_ = 3;
    }
    const uint8_t status = static_cast<uint8_t>((activated_ ? 1 : 0) | (goTo_ ? 0x08 : 0) | state_ << 4 | object_ << 6);
    reg(robotiq::kInputRegister) = static_cast<uint16_t>(status << 8);
    reg(robotiq::kInputRegister + 1) = static_cast<uint16_t>(fault.load() << 8 | target_);
    reg(robotiq::kInputRegister + 2) = static_cast<uint16_t>(position_ << 8 | 0x10);
  }

  modbus_t* ctx_ = nullptr;
  modbus_mapping_t* map_ = nullptr;
  int listen_ = -1, client_ = -1;
  uint16_t port_ = 0;
  bool activated_ = false, goTo_ = false;
  int activating_ = 0, state_ = 0, object_ = 0, position_ = 0, target_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

ModbusGripperOptions optionsFor(uint16_t port) {
  ModbusGripperOptions o;
  o.name = "hand";
  o.host = "127.0.0.1";
  o.port = port;
  o.pollPeriod = 0.005;
  o.replyTimeout = 0.05;
  o.reconnectEvery = 0.05;
  return o;
}

std::string deviceName(uint16_t port) { return "Modbus gripper 'hand' at 127.0.0.1:" + std::to_string(port); }

}  // namespace

TEST_CASE("Robotiq registers: the manual's bytes decode to the status fields") {
  // The manual's example answer after closing on an object: B9 00 | 00 FF | BD 00.
  const uint16_t registers[robotiq::kRegisters] = {0xB900, 0x00FF, 0xBD00};
  const robotiq::Status s = robotiq::decode(registers);
  CHECK(s.activated);
  CHECK(s.goTo);
  CHECK(s.state == 3);
  CHECK(s.object == 2);
  CHECK(s.fault == 0);
  CHECK(s.requestEcho == 0xFF);
  CHECK(s.position == 0xBD);
  CHECK(std::string(robotiq::faultText(0x0E)) == "overcurrent triggered");
}

TEST_CASE("Modbus gripper driver: activates, closes on an object, opens") {
  RobotiqResponder hand;
  auto gripper = ModbusGripper::start(optionsFor(hand.port()));
  REQUIRE(gripper.ok());
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Ok; }));
  CHECK(hand.activations == 1);
  CHECK((*gripper)->why().empty());
  CHECK((*gripper)->read().width == doctest::Approx(0.085));

  (*gripper)->command(true);
  REQUIRE(waitFor([&] { return (*gripper)->read().grasped; }));
  CHECK(hand.lastRequest == 255);
  const GripperReading held = (*gripper)->read();
  CHECK_FALSE(held.moving);
  CHECK(held.width == doctest::Approx(0.085 * (255 - 150) / 255.0));

  (*gripper)->command(false);
  REQUIRE(waitFor([&] { return hand.lastRequest == 0 && (*gripper)->read().width == doctest::Approx(0.085); }));
  CHECK_FALSE((*gripper)->read().grasped);
  CHECK((*gripper)->health() == GripperHealth::Ok);
}

TEST_CASE("Modbus gripper driver: a fault bit is Fault with the manual's text, until it clears") {
  RobotiqResponder hand;
  auto gripper = ModbusGripper::start(optionsFor(hand.port()));
  REQUIRE(gripper.ok());
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Ok; }));
  hand.fault = 0x0E;
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Fault; }));
  CHECK((*gripper)->why() == deviceName(hand.port()) + ": fault gFLT 0x0E: overcurrent triggered");
  {
    char detail[256];  // what the arm controller quotes, through the gripper interface
    static_cast<const labseq::arm::Gripper&>(**gripper).healthDetail(detail, sizeof detail);
    CHECK(std::string(detail) == (*gripper)->why());
  }
  // A command while faulted is dropped: the gripper keeps what it holds.
  (*gripper)->command(true);
  test::sleepSeconds(0.05);
  CHECK(hand.lastRequest == -1);
  hand.fault = 0;
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Ok; }));
  CHECK(hand.lastRequest == -1);  // and not replayed afterwards
}

TEST_CASE("Modbus gripper driver: losing its activation is a Fault, not a new activation stroke") {
  RobotiqResponder hand;
  auto gripper = ModbusGripper::start(optionsFor(hand.port()));
  REQUIRE(gripper.ok());
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Ok; }));
  hand.resetActivation = true;
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Fault; }));
  CHECK((*gripper)->why().find("lost its activation") != std::string::npos);
  test::sleepSeconds(0.05);
  CHECK(hand.activations == 1);
  CHECK((*gripper)->health() == GripperHealth::Fault);
}

TEST_CASE("Modbus gripper driver: no reply is Silent, a reply to another transaction is BadFrame") {
  RobotiqResponder hand;
  auto gripper = ModbusGripper::start(optionsFor(hand.port()));
  REQUIRE(gripper.ok());
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Ok; }));
  hand.silent = true;
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Silent; }));
  CHECK((*gripper)->why().find(deviceName(hand.port()) + ": reading the gripper status") == 0);
  CHECK((*gripper)->why().find("no reply within 0.050 s") != std::string::npos);
  hand.silent = false;
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Ok; }));

  hand.badReplies = true;
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::BadFrame; }));
  CHECK((*gripper)->why().find(deviceName(hand.port()) + ": reading the gripper status: ") == 0);
  hand.badReplies = false;
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Ok; }));
  CHECK(hand.connections == 1);
}

TEST_CASE("Modbus gripper driver: a dropped connection is Disconnected, then reconnected without a new activation") {
  RobotiqResponder hand;
  ModbusGripperOptions o = optionsFor(hand.port());
  o.reconnectEvery = 0.3;  // long enough to see Disconnected before the reconnection
  auto gripper = ModbusGripper::start(o);
  REQUIRE(gripper.ok());
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Ok; }));
  hand.dropClient = true;
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Disconnected; }));
  CHECK((*gripper)->why().find(deviceName(hand.port())) == 0);
  REQUIRE(waitFor([&] { return hand.connections == 2 && (*gripper)->health() == GripperHealth::Ok; }));
  CHECK(hand.activations == 1);  // it was still activated
  (*gripper)->command(true);
  CHECK(waitFor([&] { return (*gripper)->read().grasped; }));
}

TEST_CASE("Modbus gripper driver: bad options are refused up front, a missing gripper is Disconnected") {
  ModbusGripperOptions o = optionsFor(502);
  o.serialDevice = "/dev/ttyUSB0";
  auto r = ModbusGripper::start(o);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message == "Modbus gripper 'hand': give either a host (Modbus TCP) or a serial device (Modbus RTU)");
  o = optionsFor(502);
  o.slaveId = 300;
  CHECK_FALSE(ModbusGripper::start(o).ok());

  uint16_t deadPort;
  {
    RobotiqResponder gone;
    deadPort = gone.port();
  }
  auto missing = ModbusGripper::start(optionsFor(deadPort));
  REQUIRE(missing.ok());
  REQUIRE(waitFor([&] { return (*missing)->why().find("cannot connect") != std::string::npos; }));
  CHECK((*missing)->health() == GripperHealth::Disconnected);
  (*missing)->command(true);  // harmless: nothing to send it to, and it is not replayed later
  CHECK((*missing)->health() == GripperHealth::Disconnected);
}
