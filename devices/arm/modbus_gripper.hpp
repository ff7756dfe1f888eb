// A Robotiq 2F-85-class gripper over Modbus TCP or RTU (libmodbus), with the register map of the
// Robotiq 2F-85/2F-140 instruction manual, section 4 "Control" (4.3 robot output registers,
// 4.4 robot input registers, 4.7 Modbus RTU: output at 0x03E8, input at 0x07D0, slave 9):
//   output 0x03E8..0x03EA: ACTION REQUEST (rACT bit 0, rGTO bit 3) | reserved,
//                          reserved | POSITION REQUEST rPR, SPEED rSP | FORCE rFR
//   input  0x07D0..0x07D2: GRIPPER STATUS (gACT bit 0, gGTO bit 3, gSTA bits 4-5, gOBJ bits 6-7) | reserved,
//                          FAULT STATUS (gFLT low nibble, kFLT high) | POSITION REQUEST ECHO gPR,
//                          POSITION gPO | CURRENT gCU
// (the high byte of each register first). A driver thread polls the status every pollPeriod and
// writes a command when one is pending; command() and read() only touch atomics and a triple
// buffer. On a fault the driver sends nothing: the gripper keeps its grip (the safe state while
// holding a tube) and health() says Fault until the gripper's fault clears.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "devices/arm/gripper.hpp"
#include "devices/arm/triple_buffer.hpp"
#include "devices/common/result.hpp"

struct _modbus;

namespace labseq::arm {

namespace robotiq {
constexpr int kOutputRegister = 0x03E8;
constexpr int kInputRegister = 0x07D0;
constexpr int kRegisters = 3;
constexpr uint8_t kActivate = 0x01, kGoTo = 0x08;  // ACTION REQUEST bits rACT, rGTO

struct Status {
  bool activated = false;   // gACT
  bool goTo = false;        // gGTO
  uint8_t state = 0;        // gSTA: 0 reset, 1 activating, 3 activation complete
  uint8_t object = 0;       // gOBJ: 0 moving, 1 contact while opening, 2 contact while closing, 3 at request
  uint8_t fault = 0;        // gFLT
  uint8_t requestEcho = 0;  // gPR
  uint8_t position = 0;     // gPO: 0 open .. 255 closed
  uint8_t current = 0;      // gCU
};
Status decode(const uint16_t (&registers)[kRegisters]);
// The manual's text for a gFLT code ("" for 0).
const char* faultText(uint8_t fault);
}  // namespace robotiq

struct ModbusGripperOptions {
  std::string name = "gripper";  // the robot configuration's name for it, in every message
  // Modbus TCP when host is set, else Modbus RTU on serialDevice.
  std::string host;
  uint16_t port = 502;
  std::string serialDevice;  // e.g. /dev/ttyUSB0 (the 2F-85's RS-485 converter)
  int baud = 115200;
  char parity = 'N';
  int dataBits = 8;
  int stopBits = 1;
  int slaveId = 9;
  uint8_t speed = 255;         // rSP
  uint8_t force = 128;         // rFR
  double openWidth = 0.085;    // m at gPO = 0; the driver maps 0..255 linearly to openWidth..0
  bool activate = true;        // activate on connection if the gripper is not (the fingers travel fully once)
  double pollPeriod = 0.02;    // s between status reads
  double replyTimeout = 0.1;   // s: no reply within it is health Silent
  double reconnectEvery = 0.5; // s between connection attempts
};

class ModbusGripper final : public Gripper {
 public:
  // Validates the options and starts the driver thread; it connects in the background.
  static Result<std::unique_ptr<ModbusGripper>> start(ModbusGripperOptions options);
  ~ModbusGripper() override;
  ModbusGripper(const ModbusGripper&) = delete;
  ModbusGripper& operator=(const ModbusGripper&) = delete;

  // Open or close at the configured speed and force. Taken by the driver thread at its next poll;
  // a command given while the gripper is not Ok is dropped (nothing replays it later).
  void command(bool close) override;
  // From one thread only (the control step): the slot has one reader.
  GripperReading read() const override;
  GripperHealth health() const override;
  // Why the health is what it is, naming the gripper and its address ("" while all is well).
  // Not for the control step: it takes a lock and copies a string.
  std::string why() const;
  // why(), into a fixed buffer: what the robot's error message quotes.
  void healthDetail(char* out, std::size_t size) const override;

 private:
  explicit ModbusGripper(ModbusGripperOptions options);
  void run();
  bool connectOnce();
  bool poll();  // one status read (and pending write); false when the link is gone
  bool writeRequest(uint8_t action, uint8_t position);
  bool linkError(const char* what);  // classifies errno after a failed call; false: reconnect
  void disconnect();
  void setHealth(GripperHealth health, const std::string& why);

  ModbusGripperOptions options_;
  std::string device_;  // "Modbus gripper 'gripper' at host:port" or "... on /dev/ttyUSB0"
  _modbus* ctx_ = nullptr;
  std::atomic<bool> stop_{false};
  std::atomic<GripperHealth> health_{GripperHealth::Disconnected};
  std::atomic<uint32_t> commandSerial_{0};  // incremented by command()
  std::atomic<bool> commandClose_{false};
  uint32_t doneSerial_ = 0;                 // driver thread: the last command handled
  bool activationSent_ = false;             // this connection activated it, or found it activated
  mutable std::mutex whyMutex_;
  std::string why_;
  mutable TripleBuffer<GripperReading> reading_;
  std::thread thread_;
};

}  // namespace labseq::arm
