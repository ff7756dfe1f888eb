// The Modbus gripper driver over Modbus RTU, against a responder on the other end of a
// pseudo-terminal: RTU framing and CRC-16 written out here from the Modbus over Serial Line
// specification (section 2.5.1.2, CRC: polynomial 0xA001 reflected, low byte first), answering
// FC03 at 0x07D0 and FC16 at 0x03E8 as the Robotiq 2F-85 manual, section 4.7 (Modbus RTU, slave 9).
#include <doctest/doctest.h>

#include <poll.h>
#include <pty.h>
#include <unistd.h>

#include <atomic>
#include <thread>
#include <vector>

#include "devices/arm/modbus_gripper.hpp"
#include "test/devices/drivers/wait.hpp"

using namespace labseq;
using namespace labseq::arm;
using labseq::test::waitFor;

namespace {

uint16_t crc16(const uint8_t* data, size_t n) {
  uint16_t crc = 0xFFFF;
  for (size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int b = 0; b < 8; ++b) crc = (crc & 1) ? static_cast<uint16_t>((crc >> 1) ^ 0xA001) : static_cast<uint16_t>(crc >> 1);
  }
  return crc;
}

class RtuResponder {
 public:
  RtuResponder() {
    char name[128];
    REQUIRE(::openpty(&master_, &slave_, name, nullptr, nullptr) == 0);
    path_ = name;
    thread_ = std::thread([this] { run(); });
  }
  ~RtuResponder() {
    stop_ = true;
    thread_.join();
    ::close(master_);
    ::close(slave_);
  }
  const std::string& path() const { return path_; }

  std::atomic<bool> silent{false};
  std::atomic<bool> corruptCrc{false};
  std::atomic<int> lastRequest{-1};  // rPR of the last FC16 with rGTO
  std::atomic<int> goodFrames{0};
  std::atomic<int> damagedFrames{0};  // requests with a wrong CRC or slave address

 private:
  void reply(std::vector<uint8_t> frame) {
    uint16_t crc = crc16(frame.data(), frame.size());
    if (corruptCrc) crc ^= 0x5555;
    frame.push_back(static_cast<uint8_t>(crc & 0xFF));
    frame.push_back(static_cast<uint8_t>(crc >> 8));
    (void)!::write(master_, frame.data(), frame.size());
  }

  void run() {
    std::vector<uint8_t> in;
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 2) <= 0) continue;
      uint8_t chunk[256];
      const ssize_t n = ::read(master_, chunk, sizeof chunk);
      if (n <= 0) continue;
      in.insert(in.end(), chunk, chunk + n);
      while (in.size() >= 8) {
        const size_t need = in[1] == 0x10 ? (in.size() >= 7 ? 9u + in[6] : SIZE_MAX) : 8u;
        if (need == SIZE_MAX || in.size() < need) break;
        std::vector<uint8_t> frame(in.begin(), in.begin() + static_cast<long>(need));
        in.erase(in.begin(), in.begin() + static_cast<long>(need));
        const uint16_t crc = crc16(frame.data(), need - 2);
        if (frame[0] != 9 || frame[need - 2] != (crc & 0xFF) || frame[need - 1] != (crc >> 8)) {
          ++damagedFrames;
          in.clear();  // not ours, or damaged: a real slave stays quiet
          continue;
        }
        ++goodFrames;
        if (silent) continue;
        const int address = frame[2] << 8 | frame[3];
        if (frame[1] == 0x03 && address == robotiq::kInputRegister) {
          // Activated, at rest, fingers at 0x40; the manual's gSTA = 3 and gOBJ = 3.
          reply({9, 0x03, 6, 0xF9, 0x00, 0x00, 0x00, 0x40, 0x00});
        } else if (frame[1] == 0x10 && address == robotiq::kOutputRegister) {
          if (frame[7] & robotiq::kGoTo) lastRequest = frame[10];
          reply({9, 0x10, frame[2], frame[3], frame[4], frame[5]});
        }
      }
    }
  }

  int master_ = -1, slave_ = -1;
  std::string path_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace

TEST_CASE("Modbus gripper driver over RTU: CRC-framed polls and commands, a bad CRC is BadFrame, no reply is Silent") {
  RtuResponder line;
  ModbusGripperOptions o;
  o.name = "hand";
  o.serialDevice = line.path();
  o.pollPeriod = 0.005;
  o.replyTimeout = 0.05;
  o.reconnectEvery = 0.05;
  auto gripper = ModbusGripper::start(o);
  REQUIRE(gripper.ok());
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Ok; }));
  CHECK((*gripper)->read().width == doctest::Approx(0.085 * (255 - 0x40) / 255.0));

  (*gripper)->command(true);
  REQUIRE(waitFor([&] { return line.lastRequest == 255; }));

  line.corruptCrc = true;
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::BadFrame; }));
  CHECK((*gripper)->why().find("Modbus gripper 'hand' on " + line.path() + ": reading the gripper status: ") == 0);
  line.corruptCrc = false;
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Ok; }));

  line.silent = true;
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Silent; }));
  line.silent = false;
  REQUIRE(waitFor([&] { return (*gripper)->health() == GripperHealth::Ok; }));
  CHECK(line.goodFrames > 4);
  CHECK(line.damagedFrames == 0);  // every request the driver framed had slave 9 and a right CRC
}
