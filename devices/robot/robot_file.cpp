#include "devices/robot/robot_file.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace labseq::robot {

namespace {

using nlohmann::json;

// Drivers by backend: what a robot file may name (the protocol and address in docs/robot.md).
const char* const kDrivers[kBackendCount] = {
    "",                       // arm: the PA-10's ARCNET is out of reach (docs/arm.md)
    "ati-netft",              // forcetorque: ATI Net F/T, RDT over UDP
    "modbus-rtu, modbus-tcp", // gripper: libmodbus
    "v4l2",                   // cameras
    "sick-lms",               // lasers: SICK LMS1xx/5xx, CoLa A over TCP
    "socketcan",              // drive and gyro
    "",                       // barcode
    "",                       // lab devices
};

Error bad(const std::string& origin, const std::string& where, const std::string& why) {
  return Error{ErrorCode::Invalid, "robot file " + origin + ": " + where + ": " + why};
}

bool listed(const std::string& list, const std::string& name) {
  std::size_t at = 0;
  while (at < list.size()) {
    const std::size_t end = std::min(list.find(", ", at), list.size());
    if (list.compare(at, end - at, name) == 0) return true;
    at = end + 2;
  }
  return false;
}

Result<BackendChoice> parseBackend(const json& j, Backend b, const std::string& origin) {
  const std::string where = std::string("backends.") + backendName(b);
  const std::string drivers = knownDrivers(b);
  const std::string known = "known: sim" + (drivers.empty() ? std::string() : ", " + drivers);
  BackendChoice c;
  if (j.is_string()) {
    c.driver = j.get<std::string>();
    if (!c.simulated()) return bad(origin, where, "\"" + c.driver + "\" needs an address: write {\"driver\": \"" + c.driver + "\", \"address\": \"...\"}");
    return c;
  }
  if (!j.is_object()) return bad(origin, where, "is " + j.dump() + "; write \"sim\" or {\"driver\": NAME, \"address\": ADDRESS} (" + known + ")");
  for (const auto& [key, value] : j.items())
    if (key != "driver" && key != "address") return bad(origin, where, "unknown key '" + key + "' (known: driver, address)");
  if (!j.contains("driver") || !j["driver"].is_string()) return bad(origin, where + ".driver", "missing (" + known + ")");
  c.driver = j["driver"].get<std::string>();
  if (!c.simulated() && !listed(drivers, c.driver)) return bad(origin, where + ".driver", "unknown driver '" + c.driver + "' (" + known + ")");
  if (j.contains("address")) {
    if (!j["address"].is_string()) return bad(origin, where + ".address", "is " + j["address"].dump() + "; give text");
    c.address = j["address"].get<std::string>();
  }
  if (!c.simulated() && c.address.empty()) return bad(origin, where + ".address", "missing: driver '" + c.driver + "' needs the device's address");
  return c;
}

Result<std::string> path(const json& doc, const char* key, const std::string& origin, const std::filesystem::path& base) {
  if (!doc.contains(key)) return std::string();
  if (!doc[key].is_string() || doc[key].get<std::string>().empty()) return bad(origin, key, "is " + doc[key].dump() + "; give a path");
  const std::filesystem::path p = doc[key].get<std::string>();
  return (p.is_absolute() ? p : base / p).lexically_normal().string();
}

}  // namespace

const char* backendName(Backend b) {
  switch (b) {
    case Backend::Arm: return "arm";
    case Backend::ForceTorque: return "forcetorque";
    case Backend::Gripper: return "gripper";
    case Backend::Cameras: return "cameras";
    case Backend::Lasers: return "lasers";
    case Backend::Drive: return "drive";
    case Backend::Barcode: return "barcode";
    case Backend::LabDevices: return "labdevices";
  }
  return "?";
}

std::string knownDrivers(Backend b) { return kDrivers[static_cast<std::size_t>(b)]; }

Result<RobotFile> RobotFile::parse(std::string_view text, const std::string& origin, const std::filesystem::path& base) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    return Error{ErrorCode::Invalid, "robot file " + origin + ": not JSON: " + e.what()};
  }
  if (!doc.is_object()) return bad(origin, "top level", "a robot file is an object {\"format\": 1, \"backends\": {...}, ...}");
  for (const auto& [key, value] : doc.items())
    if (key != "format" && key != "comment" && key != "map" && key != "models" && key != "inventory" && key != "backends")
      return bad(origin, "top level", "unknown key '" + key + "' (known: format, comment, map, models, inventory, backends)");
  if (!doc.contains("format") || doc["format"] != 1) return bad(origin, "format", "must be 1 (this labseq reads robot file format 1)");
  RobotFile f;
  f.origin = origin;
  auto map = path(doc, "map", origin, base);
  if (!map) return map.error();
  auto models = path(doc, "models", origin, base);
  if (!models) return models.error();
  auto inventory = path(doc, "inventory", origin, base);
  if (!inventory) return inventory.error();
  f.mapFile = *map;
  f.modelDir = *models;
  f.inventoryFile = *inventory;
  if (!doc.contains("backends") || !doc["backends"].is_object()) return bad(origin, "backends", "missing: an object of backend -> \"sim\" or a driver");
  const json& backends = doc["backends"];
  std::string names;
  for (std::size_t i = 0; i < kBackendCount; ++i) names += std::string(i ? ", " : "") + backendName(static_cast<Backend>(i));
  for (const auto& [key, value] : backends.items()) {
    bool known = false;
    for (std::size_t i = 0; i < kBackendCount; ++i) known = known || key == backendName(static_cast<Backend>(i));
    if (!known) return bad(origin, "backends", "unknown backend '" + key + "' (the backends: " + names + ")");
  }
  for (std::size_t i = 0; i < kBackendCount; ++i) {
    const Backend b = static_cast<Backend>(i);
    if (!backends.contains(backendName(b)))
      return bad(origin, std::string("backends.") + backendName(b), "missing: name every backend, \"sim\" or a driver (the backends: " + names + ")");
    auto c = parseBackend(backends[backendName(b)], b, origin);
    if (!c) return c.error();
    f.backends[i] = *c;
  }
  return f;
}

Result<RobotFile> RobotFile::load(const std::string& file) {
  std::ifstream in(file);
  if (!in) return Error{ErrorCode::NotFound, "robot file " + file + ": cannot read the file"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), file, std::filesystem::path(file).parent_path());
}

}  // namespace labseq::robot
