#include "devices/robot/drivers.hpp"

#include <charconv>
#include <string_view>

#include "devices/arm/ati_netft.hpp"
#include "devices/arm/modbus_gripper.hpp"
#include "devices/platform/sick_lms.hpp"
#include "devices/platform/socket_can.hpp"
#include "devices/vision/v4l2_camera.hpp"

namespace labseq::robot {

namespace {

const BackendChoice& choice(const BackendChoices& c, Backend b) { return c[static_cast<std::size_t>(b)]; }

Error refused(Backend b, const BackendChoice& c, const std::string& why) {
  return Error{ErrorCode::Refused, std::string("backend '") + backendName(b) + "': " + c.driver + " at " + c.address + ": " + why};
}

bool parsePort(std::string_view text, uint16_t& port) {
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size() || value == 0 || value > 65535) return false;
  port = static_cast<uint16_t>(value);
  return true;
}

// "host", "host:port", an IPv6 address alone, or "[IPv6]" / "[IPv6]:port" (the port defaults to
// the protocol's).
bool hostPort(std::string_view text, std::string& host, uint16_t& port) {
  if (!text.empty() && text.front() == '[') {
    const std::size_t close = text.find(']');
    if (close == std::string_view::npos || close == 1) return false;
    host = std::string(text.substr(1, close - 1));
    const std::string_view rest = text.substr(close + 1);
    return rest.empty() || (rest.front() == ':' && parsePort(rest.substr(1), port));
  }
  const std::size_t colon = text.find(':');
  if (colon != std::string_view::npos && text.find(':', colon + 1) != std::string_view::npos) {  // IPv6 without a port
    host = std::string(text);
    return true;
  }
  host = std::string(text.substr(0, colon));
  if (host.empty() || host.find_first_of(" \t,") != std::string::npos) return false;
  return colon == std::string_view::npos || parsePort(text.substr(colon + 1), port);
}

}  // namespace

bool anyDriver(const BackendChoices& choices) {
  for (const BackendChoice& c : choices)
    if (!c.simulated()) return true;
  return false;
}

std::string describeDrivers(const BackendChoices& choices) {
  std::string out;
  for (std::size_t i = 0; i < kBackendCount; ++i)
    if (!choices[i].simulated())
      out += (out.empty() ? "" : ", ") + std::string(backendName(static_cast<Backend>(i))) + ": " + choices[i].driver + " at " + choices[i].address;
  return out;
}

Drivers::Drivers() = default;
Drivers::~Drivers() = default;

Result<std::unique_ptr<Drivers>> Drivers::start(const BackendChoices& choices) {
  std::unique_ptr<Drivers> d(new Drivers);
  if (const BackendChoice& c = choice(choices, Backend::ForceTorque); !c.simulated()) {
    arm::AtiNetFtOptions o;
    o.name = "forcetorque";
    if (!hostPort(c.address, o.host, o.port)) return refused(Backend::ForceTorque, c, "write the address as host or host:port");
    auto s = arm::AtiNetFt::start(o);
    if (!s) return refused(Backend::ForceTorque, c, s.error().message);
    d->forceTorque_ = std::move(*s);
  }
  if (const BackendChoice& c = choice(choices, Backend::Gripper); !c.simulated()) {
    arm::ModbusGripperOptions o;
    o.name = "gripper";
    if (c.driver == "modbus-tcp") {
      if (!hostPort(c.address, o.host, o.port)) return refused(Backend::Gripper, c, "write the address as host or host:port");
    } else {
      o.serialDevice = c.address;
    }
    auto g = arm::ModbusGripper::start(o);
    if (!g) return refused(Backend::Gripper, c, g.error().message);
    d->gripper_ = std::move(*g);
  }
  if (const BackendChoice& c = choice(choices, Backend::Cameras); !c.simulated()) {
    if (c.address.rfind("/dev/", 0) != 0 || c.address.size() <= 5)
      return refused(Backend::Cameras, c, "write the address as /dev/videoN or /dev/v4l/by-id/NAME");
    auto cam = std::make_unique<vision::V4l2Camera>();
    if (auto st = cam->open(c.address); !st) return refused(Backend::Cameras, c, st.error().message);
    d->camera_ = std::move(cam);
  }
  if (const BackendChoice& c = choice(choices, Backend::Lasers); !c.simulated()) {
    const std::size_t comma = c.address.find(',');
    if (comma == std::string::npos || c.address.find(',', comma + 1) != std::string::npos)
      return refused(Backend::Lasers, c, "name both scanners, the front one first: FRONT-HOST[:PORT],BACK-HOST[:PORT]");
    const std::string parts[2] = {c.address.substr(0, comma), c.address.substr(comma + 1)};
    std::unique_ptr<platform::LaserScanner>* slots[2] = {&d->front_, &d->back_};
    for (int k = 0; k < 2; ++k) {
      platform::SickLmsOptions o;
      o.name = k == 0 ? "front laser" : "back laser";
      if (!hostPort(parts[k], o.host, o.port)) return refused(Backend::Lasers, c, "'" + parts[k] + "': write host or host:port");
      auto s = platform::SickLms::start(o);
      if (!s) return refused(Backend::Lasers, c, s.error().message);
      *slots[k] = std::move(*s);
    }
  }
  if (const BackendChoice& c = choice(choices, Backend::Drive); !c.simulated()) {
    auto bus = platform::SocketCan::open(c.address);
    if (!bus) return refused(Backend::Drive, c, bus.error().message);
    d->drive_ = std::move(*bus);
  }
  return d;
}

Backends Drivers::over(const Backends& b) const {
  return {b.arm,
          forceTorque_ ? *forceTorque_ : b.forceTorque,
          gripper_ ? *gripper_ : b.gripper,
          drive_ ? *drive_ : b.can,
          front_ ? *front_ : b.frontLaser,
          back_ ? *back_ : b.backLaser,
          camera_ ? *camera_ : b.camera,
          b.barcode,
          b.labDevices,
          b.clock,
          b.observer};
}

}  // namespace labseq::robot
