#include "devices/arm/modbus_gripper.hpp"

#include <modbus.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "devices/common/copy_text.hpp"

namespace labseq::arm {

namespace robotiq {

Status decode(const uint16_t (&registers)[kRegisters]) {
  Status s;
  const uint8_t gripper = static_cast<uint8_t>(registers[0] >> 8);
  s.activated = gripper & 0x01;
  s.goTo = (gripper >> 3) & 0x01;
  s.state = (gripper >> 4) & 0x03;
  s.object = (gripper >> 6) & 0x03;
  s.fault = static_cast<uint8_t>((registers[1] >> 8) & 0x0F);
  s.requestEcho = static_cast<uint8_t>(registers[1] & 0xFF);
  s.position = static_cast<uint8_t>(registers[2] >> 8);
  s.current = static_cast<uint8_t>(registers[2] & 0xFF);
  return s;
}

const char* faultText(uint8_t fault) {
  switch (fault) {
    case 0x00: return "";
    case 0x05: return "action delayed: the activation must complete first";
    case 0x07: return "the activation bit must be set before an action";
    case 0x08: return "maximum operating temperature exceeded: let it cool";
    case 0x09: return "no communication for at least 1 second";
    case 0x0A: return "under minimum operating voltage";
    case 0x0B: return "automatic release in progress";
    case 0x0C: return "internal fault: contact the maker";
    case 0x0D: return "activation fault: check that nothing blocks the fingers";
    case 0x0E: return "overcurrent triggered";
    case 0x0F: return "automatic release completed";
    default: return "unknown fault code";
  }
}

}  // namespace robotiq

Result<std::unique_ptr<ModbusGripper>> ModbusGripper::start(ModbusGripperOptions options) {
  const std::string who = "Modbus gripper '" + options.name + "'";
  if (options.host.empty() == options.serialDevice.empty())
    return Error{ErrorCode::Invalid, who + ": give either a host (Modbus TCP) or a serial device (Modbus RTU)"};
  if (!options.host.empty() && options.port == 0) return Error{ErrorCode::Invalid, who + ": port 0"};
  if (options.serialDevice.size() && (options.baud <= 0 || (options.parity != 'N' && options.parity != 'E' && options.parity != 'O') ||
                                      options.dataBits < 5 || options.dataBits > 8 || options.stopBits < 1 || options.stopBits > 2))
    return Error{ErrorCode::Invalid, who + ": serial settings must be a positive baud rate, parity N/E/O, 5-8 data bits, 1-2 stop bits"};
  if (options.slaveId < 0 || options.slaveId > 247) return Error{ErrorCode::Invalid, who + ": slave id must be 0..247"};
  if (!(options.openWidth > 0) || !std::isfinite(options.openWidth))
    return Error{ErrorCode::Invalid, who + ": the open width must be a positive number of metres"};
  for (double s : {options.pollPeriod, options.replyTimeout, options.reconnectEvery})
    if (!(s > 0) || !std::isfinite(s)) return Error{ErrorCode::Invalid, who + ": periods and timeouts must be positive seconds"};
  std::unique_ptr<ModbusGripper> gripper(new ModbusGripper(std::move(options)));
  gripper->thread_ = std::thread([p = gripper.get()] { p->run(); });
  return gripper;
}

ModbusGripper::ModbusGripper(ModbusGripperOptions options) : options_(std::move(options)) {
  device_ = "Modbus gripper '" + options_.name + "' " +
            (options_.host.empty() ? "on " + options_.serialDevice : "at " + options_.host + ":" + std::to_string(options_.port));
  why_ = device_ + ": not connected yet";
}

ModbusGripper::~ModbusGripper() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  disconnect();
}

void ModbusGripper::command(bool close) {
  commandClose_.store(close, std::memory_order_relaxed);
  commandSerial_.fetch_add(1, std::memory_order_release);
}

GripperReading ModbusGripper::read() const { return reading_.read(); }

GripperHealth ModbusGripper::health() const { return health_.load(std::memory_order_acquire); }

std::string ModbusGripper::why() const {
  std::lock_guard lock(whyMutex_);
  return why_;
}

void ModbusGripper::healthDetail(char* out, std::size_t size) const {
  std::lock_guard lock(whyMutex_);
  copyText(why_, out, size);
}

void ModbusGripper::setHealth(GripperHealth health, const std::string& why) {
  {
    std::lock_guard lock(whyMutex_);
    why_ = why;
  }
  health_.store(health, std::memory_order_release);
}

namespace {
// Sleeps up to `seconds`, waking early when `stop` is set.
void nap(const std::atomic<bool>& stop, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!stop.load() && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::min(std::chrono::duration<double>(0.01), std::chrono::duration<double>(seconds)));
}
}  // namespace

void ModbusGripper::run() {
  while (!stop_.load()) {
    if (!connectOnce()) {
      nap(stop_, options_.reconnectEvery);
      continue;
    }
    while (!stop_.load() && poll()) nap(stop_, options_.pollPeriod);
    disconnect();
    if (!stop_.load()) nap(stop_, options_.reconnectEvery);
  }
}

bool ModbusGripper::connectOnce() {
  ctx_ = options_.host.empty()
             ? modbus_new_rtu(options_.serialDevice.c_str(), options_.baud, options_.parity, options_.dataBits, options_.stopBits)
             : modbus_new_tcp_pi(options_.host.c_str(), std::to_string(options_.port).c_str());  // a name or an IPv4/IPv6 address
  if (!ctx_) {
    setHealth(GripperHealth::Disconnected, device_ + ": cannot create the Modbus context: " + modbus_strerror(errno));
    return false;
  }
  const double timeout = options_.replyTimeout;
  modbus_set_slave(ctx_, options_.slaveId);
  modbus_set_response_timeout(ctx_, static_cast<uint32_t>(timeout), static_cast<uint32_t>(std::fmod(timeout, 1.0) * 1e6));
  if (modbus_connect(ctx_) < 0) {
    setHealth(GripperHealth::Disconnected, device_ + ": cannot connect: " + modbus_strerror(errno));
    disconnect();
    return false;
  }
  // Commands given while the link was down are dropped, not replayed now.
  doneSerial_ = commandSerial_.load(std::memory_order_acquire);
  activationSent_ = false;
  return true;
}

void ModbusGripper::disconnect() {
  if (!ctx_) return;
  modbus_close(ctx_);
  modbus_free(ctx_);
  ctx_ = nullptr;
}

bool ModbusGripper::writeRequest(uint8_t action, uint8_t position) {
  const uint16_t request[robotiq::kRegisters] = {
      static_cast<uint16_t>(action << 8), position, static_cast<uint16_t>(options_.speed << 8 | options_.force)};
  return modbus_write_registers(ctx_, robotiq::kOutputRegister, robotiq::kRegisters, request) == robotiq::kRegisters;
}

bool ModbusGripper::linkError(const char* what) {
  const int err = errno;
  const std::string text = device_ + ": " + what + ": " + modbus_strerror(err);
  if (err == ETIMEDOUT) {
    char limit[48];
    std::snprintf(limit, sizeof limit, " (no reply within %.3f s)", options_.replyTimeout);
    setHealth(GripperHealth::Silent, text + limit);
    modbus_flush(ctx_);
    return true;
  }
  if (err > MODBUS_ENOBASE) {  // a reply that is not the answer: CRC, framing, exception, wrong slave
    setHealth(GripperHealth::BadFrame, text);
    modbus_flush(ctx_);
    return true;
  }
  setHealth(GripperHealth::Disconnected, text);
  return false;
}

bool ModbusGripper::poll() {
  const uint32_t serial = commandSerial_.load(std::memory_order_acquire);
  if (serial != doneSerial_) {
    doneSerial_ = serial;
    if (health_.load() == GripperHealth::Ok &&
        !writeRequest(robotiq::kActivate | robotiq::kGoTo, commandClose_.load(std::memory_order_relaxed) ? 255 : 0))
      return linkError("writing the position request");
  }
  uint16_t registers[robotiq::kRegisters] = {};
  if (modbus_read_registers(ctx_, robotiq::kInputRegister, robotiq::kRegisters, registers) != robotiq::kRegisters)
    return linkError("reading the gripper status");
  const robotiq::Status s = robotiq::decode(registers);
  GripperReading reading;
  reading.width = options_.openWidth * (255 - s.position) / 255.0;
  reading.moving = s.goTo && s.object == 0;
  reading.grasped = s.object == 1 || s.object == 2;  // stopped on contact (closing, or opening for an inside grip)
  reading_.write(reading);

  char code[64];
  if (s.fault != 0) {
    std::snprintf(code, sizeof code, ": fault gFLT 0x%02X: ", s.fault);
    setHealth(GripperHealth::Fault, device_ + code + robotiq::faultText(s.fault));
    return true;
  }
  if (!s.activated || s.state != 3) {
    std::snprintf(code, sizeof code, " (gACT=%d, gSTA=%d)", s.activated, s.state);
    if (activationSent_ && s.activated == 0 && health_.load() == GripperHealth::Ok) {
      setHealth(GripperHealth::Fault, device_ + ": lost its activation" + code + ": was it power-cycled? reconnect to activate again");
      return true;
    }
    if (health_.load() == GripperHealth::Fault && activationSent_) return true;  // stays faulted until reconnected
    if (!options_.activate) {
      setHealth(GripperHealth::Fault, device_ + ": not activated" + code + " and activation is off in its options");
      return true;
    }
    if (!activationSent_) {
      // Clear rACT, then set it: the manual's activation sequence (the fingers travel fully once).
      if (!writeRequest(0, 0) || !writeRequest(robotiq::kActivate, 0)) return linkError("writing the activation request");
      activationSent_ = true;
    }
    setHealth(GripperHealth::Disconnected, device_ + ": activating" + code);
    return true;
  }
  activationSent_ = true;
  if (health_.load() != GripperHealth::Ok) setHealth(GripperHealth::Ok, "");
  return true;
}

}  // namespace labseq::arm
