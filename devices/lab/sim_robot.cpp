#include "devices/lab/sim_robot.hpp"

#include <algorithm>
#include <cstdarg>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "devices/arm/controller.hpp"
#include "devices/arm/kinematics.hpp"
#include "devices/arm/pa10_model.hpp"
#include "devices/arm/sim_backend.hpp"
#include "devices/common/copy_text.hpp"
#include "devices/vision/engine.hpp"
#include "devices/vision/lab_data.hpp"
#include "devices/vision/sim_camera.hpp"
#include "devices/lab/quantity.hpp"
#include "devices/platform/can_protocol.hpp"
#include "devices/platform/dry_run.hpp"
#include "devices/platform/map.hpp"

namespace labseq::lab {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kLookTime = 0.08;      // s: one frame grabbed and analysed
constexpr double kFingerClearance = 0.004;  // m: open fingers around a standing tube
constexpr double kGraspTolerance = 0.002;   // m: closing this far off the tube axis still centres it
constexpr double kRotorRunDown = 15.0;      // s after the stop button
constexpr double kCamHeight = 0.14;         // m: the camera's viewing height at a taught pose
constexpr int kBarcodeTries = 24;           // two turns of the tube
constexpr double kCupOrTubeWidth = 0.0145;  // m between the fingers: below, a CEDEX cup (12 mm); above, a nunc tube (17 mm)

Eigen::Isometry3d planar(double x, double y, double phi) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, 0);
  t.linear() = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

Eigen::Isometry3d pose3(const platform::Pose2& p) { return planar(p.x, p.y, p.phi); }

Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

double yaw(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }
double wrap(double a) { return std::remainder(a, 2 * std::numbers::pi); }
double lateral(const Eigen::Isometry3d& e) { return std::hypot(e.translation().x(), e.translation().y()); }

// The planar part of a transform (x, y and the rotation about z).
Eigen::Isometry3d planarPart(const Eigen::Isometry3d& t) { return planar(t.translation().x(), t.translation().y(), yaw(t)); }

std::string fmt(const char* f, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char* f, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, f);
  std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  return buf;
}

struct TubeGeometry {
  double diameter, top, below;  // m: width; top above and bottom below the grip point
};
TubeGeometry geometry(bool cedex) { return cedex ? TubeGeometry{0.012, 0.008, 0.035} : TubeGeometry{0.017, 0.015, 0.085}; }

}  // namespace

const char* faultName(FaultKind k) {
  switch (k) {
    case FaultKind::None: return "none";
    case FaultKind::BarcodeUnreadable: return "barcode";
    case FaultKind::Obstacle: return "obstacle";
    case FaultKind::DeviceMoved: return "moved";
    case FaultKind::ModelNotFound: return "model";
    case FaultKind::ForceLimit: return "force";
    case FaultKind::LidStuck: return "lid";
    case FaultKind::CanTimeout: return "can";
    case FaultKind::TubeDropped: return "drop";
  }
  return "?";
}

bool parseFault(const std::string& name, FaultKind& out) {
  for (int k = 0; k <= static_cast<int>(FaultKind::TubeDropped); ++k)
    if (name == faultName(static_cast<FaultKind>(k))) {
      out = static_cast<FaultKind>(k);
      return true;
    }
  return false;
}

struct SimRobot::Tube {
  std::string id;
  bool cedex = false;
  bool barcode = false;
  double labelAngle = 0;   // rad, where the label faces relative to the gripper's x axis
  std::string content;     // "", "sample", "supernatant", "used"
  double spun = 0;         // s in the running centrifuge
  int dev = -1, place = -1;  // where it stands (-1: held, dropped or disposed)
  bool disposed = false, dropped = false;
};

struct SimRobot::Place {
  std::string name;
  Eigen::Isometry3d grip = Eigen::Isometry3d::Identity();  // tool pose gripping a tube standing there (device frame)
  int tube = -1;  // the tube really standing there (the simulation's truth)
};

struct SimRobot::Dev {
  std::string name, kind, model;
  bool hasStation = false;
  platform::Pose2 station;
  bool hasBase = false;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d hand = Eigen::Isometry3d::Identity();  // moved by hand (device frame)
  std::map<std::string, Eigen::Isometry3d> frames;
  double clearance = 0.002, runtime = 0, window = 0.02;
  std::vector<Place> places;
  bool declaredEmpty = false;  // the inventory says it holds no tubes
  bool seen = false;           // the camera measured where it is since the platform stopped here
  Eigen::Isometry3d seenFrame = Eigen::Isometry3d::Identity();  // that frame, in the arm base frame
  // state
  bool lidOpen = false;
  double slide = 0;  // fridge: how far the lid is open (m)
  bool running = false;
  double runStart = -1, runStop = -1e9;
  bool docked = false;
  int measured = -1;          // cedex: tube index measured
  double seatedSince = -1;    // sampler
  std::string pipette;        // pipette: what the pipette holds
  int needleTube = -1;        // pipette: tube the needle is in
  bool hasFrame(const char* n) const { return frames.count(n) != 0; }
};

SimRobot::SimRobot(LabOptions options) : opt_(std::move(options)), rng_(opt_.seed * 7919 + 1), faultRng_(opt_.faultSeed * 104729 + 17) {}
SimRobot::~SimRobot() = default;

const platform::Map& SimRobot::map() const { return *map_; }
const platform::DryRun& SimRobot::platformSim() const { return *plat_; }

void SimRobot::note(std::string text) { events_.push_back(fmt("[%8.2f s] ", now_) + text); }

void SimRobot::message(std::string_view text) {
  messages_.push_back(fmt("[%8.2f s] ", now_) + std::string(text));
  operatorMessages_.push_back({now_, std::string(text)});
}

bool SimRobot::bind(const vm::Program& program, std::string& why) {
  prog_ = &program;
  // --- map and stations
  auto m = platform::Map::load(opt_.mapFile);
  if (!m) {
    why = m.error().message;
    return false;
  }
  map_ = std::make_unique<platform::Map>(std::move(*m));
  devs_.clear();
  devs_.resize(program.devices.size());
  for (std::size_t i = 0; i < program.devices.size(); ++i) {
    const vm::Device& d = program.devices[i];
    Dev& dv = devs_[i];
    dv.name = d.name;
    dv.model = d.name;
    dv.base = d.frame;
    dv.hasBase = !d.frame.isApprox(Eigen::Isometry3d::Identity());
    for (const auto& f : d.frames) dv.frames[f.name] = f.pose;
    std::string slotsSpec;
    for (const auto& [key, value] : d.properties) {
      std::string err;
      if (key == "kind") dv.kind = value;
      else if (key == "model") dv.model = value;
      else if (key == "slots") slotsSpec = value;
      else if (key == "clearance" && !parseQuantity(value, units::Dimension::Length, dv.clearance, err)) { why = "device " + d.name + ": clearance: " + err; return false; }
      else if (key == "runtime" && !parseQuantity(value, units::Dimension::Time, dv.runtime, err)) { why = "device " + d.name + ": runtime: " + err; return false; }
      else if (key == "window" && !parseQuantity(value, units::Dimension::Length, dv.window, err)) { why = "device " + d.name + ": window: " + err; return false; }
    }
    if (d.hasStation) {
      dv.hasStation = true;
      dv.station = {d.station[0], d.station[1], d.station[2]};
      if (const platform::Station* s = map_->station(d.name)) {
        const double dp = std::hypot(s->pose.x - dv.station.x, s->pose.y - dv.station.y);
        const double da = std::abs(wrap(s->pose.phi - dv.station.phi));
        if (dp > 1e-3 || da > 0.05 * kDeg) {
          why = fmt("station of device '%s' conflicts: the script says %.3f m %.3f m %.2f deg, %s says %.3f m %.3f m %.2f deg",
                    d.name.c_str(), dv.station.x, dv.station.y, dv.station.phi / kDeg, s->origin.c_str(), s->pose.x, s->pose.y,
                    s->pose.phi / kDeg);
          return false;
        }
      } else if (auto st = map_->addStation(d.name, dv.station, "device " + d.name); !st) {
        why = st.error().message;
        return false;
      }
    }
    // The motions' transforms must agree with the device's physical frames.
    for (const auto& [fname, pose] : dv.frames) {
      const std::string tname = d.name + "_" + fname;
      for (std::size_t g = 0; g < program.globalTrsfNames.size(); ++g)
        if (program.globalTrsfNames[g] == tname) {
          const Eigen::Isometry3d& t = program.globalTrsfInit[g];
          const double dp = (t.translation() - pose.translation()).norm();
          const double da = Eigen::AngleAxisd(t.linear().transpose() * pose.linear()).angle();
          if (dp > 1e-4 || da > 1e-3) {
            why = fmt("transform '%s' differs from frame '%s' of device '%s' by %.2f mm and %.3f deg", tname.c_str(), fname.c_str(),
                      d.name.c_str(), dp * 1e3, da / kDeg);
            return false;
          }
        }
    }
    (void)slotsSpec;
    dv.places.clear();
    if (dv.kind == "rack") {
      dv.places.push_back({});  // filled below once the layouts are loaded
      dv.places.clear();
    }
    devs_[i].model = dv.model;
    // remember the slot spec in `kind` extras via frames map: handled after layouts are loaded
    if (!slotsSpec.empty()) dv.frames["__slots " + slotsSpec] = Eigen::Isometry3d::Identity();
  }

  // --- vision
  auto lab = vision::loadLabData(opt_.modelDir + "/labels.txt");
  if (!lab) {
    why = lab.error().message;
    return false;
  }
  labData_ = std::make_unique<vision::LabData>(std::move(*lab));
  auto colors = labData_->colorSet();
  if (!colors) {
    why = colors.error().message;
    return false;
  }
  looks_.reset();  // a look still in flight finishes before its engine and cameras go
  vision_ = std::make_unique<vision::VisionEngine>(std::move(*colors));
  if (auto st = vision_->loadModels(opt_.modelDir); !st) {
    why = st.error().message;
    return false;
  }
  for (const auto& c : program.colors) {
    auto a = labData_->colorAngle(c.name);
    if (!a) {
      why = "color '" + c.name + "' of the scripts is not a color of the vision models (" + opt_.modelDir + "/labels.txt)";
      return false;
    }
    if (std::abs(wrap(*a - c.angle)) > 0.5 * kDeg) {
      why = fmt("color '%s': the scripts say %.1f deg, the vision models %.1f deg", c.name.c_str(), c.angle / kDeg, *a / kDeg);
      return false;
    }
  }
  cameras_.clear();
  cameras_.resize(devs_.size());
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    const vision::DeviceLayout* layout = labData_->device(devs_[i].model);
    if (layout) cameras_[i] = std::make_unique<vision::SimCamera>(*labData_, *layout, vision::CameraModel{}, opt_.seed * 31 + i);
  }
  std::vector<vision::SimCamera*> renderers;
  for (const auto& c : cameras_) renderers.push_back(c.get());
  toolCamera_ = std::make_unique<SimToolCamera>(std::move(renderers), [this] { return cameraScene(); });
  looks_ = std::make_unique<robot::Looks>(*vision_, *toolCamera_, opt_.snapshotDir);

  // --- places, then the tubes in them (from the inventory, or the built-in lab of docs/lab.md)
  tubes_.clear();
  int serial = 0;
  auto newTube = [&](bool cedex, bool barcode, const std::string& content) {
    Tube t;
    t.cedex = cedex;
    t.barcode = barcode;
    t.content = content;
    char id[32];
    std::snprintf(id, sizeof id, "%s%06llu", barcode ? "BC" : cedex ? "CX" : "NU",
                  static_cast<unsigned long long>((opt_.seed * 1000 + static_cast<uint64_t>(++serial)) % 1000000));
    t.id = id;
    tubes_.push_back(t);
    return static_cast<int>(tubes_.size() - 1);
  };
  auto stock = [&](int dev, int place, int tube) {
    devs_[dev].places[place].tube = tube;
    tubes_[tube].dev = dev;
    tubes_[tube].place = place;
  };
  std::vector<std::string> slotSpecs(devs_.size());
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    Dev& dv = devs_[i];
    std::string& spec = slotSpecs[i];
    for (auto it = dv.frames.begin(); it != dv.frames.end();)
      if (it->first.rfind("__slots ", 0) == 0) {
        spec = it->first.substr(8);
        it = dv.frames.erase(it);
      } else {
        ++it;
      }
    const Eigen::Isometry3d grip = dv.hasFrame("grip") ? dv.frames["grip"] : Eigen::Isometry3d::Identity();
    if (dv.kind == "rack") {
      const vision::DeviceLayout* layout = labData_->device(dv.model);
      if (!layout || layout->slots.empty()) {
        why = "rack '" + dv.name + "': model '" + dv.model + "' has no slots in " + opt_.modelDir + "/labels.txt";
        return false;
      }
      for (std::size_t s = 0; s < layout->slots.size(); ++s)
        dv.places.push_back({fmt("slot%zu", s + 1), translation(layout->slots[s].x, layout->slots[s].y, 0) * grip, -1});
    } else if (dv.kind == "fridge") {
      for (int s = 1; s <= 16; ++s) {
        auto it = dv.frames.find(fmt("slot%d", s));
        if (it == dv.frames.end()) break;
        dv.places.push_back({it->first, it->second * grip, -1});
      }
    } else if (dv.kind == "sampler" || dv.kind == "centrifuge" || dv.kind == "cedex") {
      if (!dv.hasFrame("grip")) {
        why = "device '" + dv.name + "' (" + dv.kind + ") needs a frame 'grip' (where a tube stands)";
        return false;
      }
      dv.places.push_back({dv.kind == "centrifuge" ? "cage" : dv.kind == "cedex" ? "disk" : "holder", grip, -1});
    }
    if (dv.kind == "charger") dv.docked = true;
  }
  if (opt_.inventory) {
    const Inventory& inv = *opt_.inventory;
    for (const auto& [name, entry] : inv.devices) {
      int dev = -1;
      for (std::size_t i = 0; i < devs_.size(); ++i)
        if (devs_[i].name == name) dev = static_cast<int>(i);
      if (dev < 0) {
        why = "inventory " + inv.origin + ": device '" + name + "' is not a device of the scripts";
        return false;
      }
      Dev& dv = devs_[dev];
      dv.declaredEmpty = entry.declaredEmpty;
      std::string names;
      for (const Place& p : dv.places) names += (names.empty() ? "" : ", ") + p.name;
      if ((entry.fill || !entry.places.empty()) && dv.places.empty()) {
        why = "inventory " + inv.origin + ": device '" + name + "' (" + (dv.kind.empty() ? "device" : dv.kind) + ") has no places for tubes";
        return false;
      }
      auto add = [&](int place, const InventoryTube& t) {
        const int tube = newTube(t.cedex, t.labelled, t.contents);
        if (!t.barcode.empty()) tubes_[tube].id = t.barcode;
        stock(dev, place, tube);
      };
      for (const auto& [place, t] : entry.places) {
        int found = -1;
        for (std::size_t p = 0; p < dv.places.size(); ++p)
          if (dv.places[p].name == place) found = static_cast<int>(p);
        if (found < 0) {
          why = "inventory " + inv.origin + ": device '" + name + "' has no place '" + place + "' (its places: " + names + ")";
          return false;
        }
        add(found, t);
      }
      if (entry.fill) {
        std::string first;  // a fill that gives a code: only one place may receive it (Inventory::parse checks the rest)
        for (std::size_t p = 0; p < dv.places.size(); ++p) {
          if (dv.places[p].tube >= 0) continue;
          if (!entry.fill->barcode.empty() && !first.empty()) {
            why = "inventory " + inv.origin + ": devices." + name + ".fill.barcode: \"" + entry.fill->barcode + "\" would label the tubes of " +
                  first + " and " + name + " " + dv.places[p].name + " (a barcode names one tube; give each place its own)";
            return false;
          }
          first = name + " " + dv.places[p].name;
          add(static_cast<int>(p), *entry.fill);
        }
      }
    }
    // The codes the lab makes up (for "barcode": true) must not repeat one the file gives.
    for (std::size_t a = 0; a < tubes_.size(); ++a)
      for (std::size_t b = 0; b < a; ++b)
        if (tubes_[a].barcode && tubes_[b].barcode && tubes_[a].id == tubes_[b].id) {
          why = "inventory " + inv.origin + ": barcode \"" + tubes_[a].id + "\" is on two tubes (" + devs_[tubes_[b].dev].name + " " +
                devs_[tubes_[b].dev].places[tubes_[b].place].name + " and " + devs_[tubes_[a].dev].name + " " +
                devs_[tubes_[a].dev].places[tubes_[a].place].name + "): the lab makes up the codes BC<6 digits> for \"barcode\": true; "
                "give a code of another form";
          return false;
        }
  } else {  // the built-in inventory: full racks, an earlier sample in the freezer, the last CEDEX cup
    for (std::size_t i = 0; i < devs_.size(); ++i) {
      Dev& dv = devs_[i];
      const int dev = static_cast<int>(i);
      if (dv.kind == "rack") {
        const bool cedex = slotSpecs[i].find("cedex") != std::string::npos, barcode = slotSpecs[i].find("barcode") != std::string::npos;
        for (std::size_t s = 0; s < dv.places.size(); ++s) stock(dev, static_cast<int>(s), newTube(cedex, barcode, ""));
      } else if (dv.kind == "fridge" && !dv.places.empty()) {
        stock(dev, 0, newTube(false, true, "supernatant"));
      } else if (dv.kind == "cedex") {
        stock(dev, 0, newTube(true, false, "used"));
      }
    }
  }
  int held = -1;  // the tube in the gripper at the start: the robot's inventory holds it there too
  if (opt_.held) {
    held = newTube(opt_.held->cedex, opt_.held->labelled, opt_.held->contents);
    if (!opt_.held->barcode.empty()) tubes_[held].id = opt_.held->barcode;
    for (std::size_t t = 0; t + 1 < tubes_.size(); ++t)
      if (tubes_[t].barcode && tubes_[held].barcode && tubes_[t].id == tubes_[held].id) {
        why = "inventory " + inventoryOrigin() + ": barcode \"" + tubes_[held].id + "\" is on the tube in the gripper and on the one in " +
              devs_[tubes_[t].dev].name + " " + devs_[tubes_[t].dev].places[tubes_[t].place].name + " (a barcode names one tube)";
        return false;
      }
  }
  startTracking();
  if (held >= 0) tracker_.stockGripper(held);
  inventoryStart_ = inventoryJson();

  // --- faults that change the lab before the run
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<HandDisplacement> moved = opt_.moved;
  if (opt_.fault == FaultKind::DeviceMoved) {
    std::vector<int> candidates;
    for (std::size_t i = 0; i < devs_.size(); ++i)
      if (cameras_[i] && devs_[i].hasBase) candidates.push_back(static_cast<int>(i));
    if (!candidates.empty()) {
      const int pick = candidates[faultRng_() % candidates.size()];
      const double r = 0.010 * std::sqrt(0.5 * (uni(faultRng_) + 1)), a = std::numbers::pi * uni(faultRng_);
      moved.push_back({devs_[pick].name, r * std::cos(a), r * std::sin(a), 5 * kDeg * uni(faultRng_)});
    }
  }
  for (const auto& h : moved) {
    int found = -1;
    for (std::size_t i = 0; i < devs_.size(); ++i)
      if (devs_[i].name == h.device) found = static_cast<int>(i);
    if (found < 0) {
      why = "moved device '" + h.device + "' is not a device of the scripts";
      return false;
    }
    // the device frame's z points down into the device: raised is -z
    devs_[found].hand = planar(h.dx, h.dy, h.dtheta) * translation(0, 0, -h.raised) *
                        Eigen::Isometry3d(Eigen::AngleAxisd(h.tiltY, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(h.tiltX, Eigen::Vector3d::UnitX()));
    note(fmt("device %s moved by hand: %.1f mm, %.1f mm, %.2f deg", h.device.c_str(), h.dx * 1e3, h.dy * 1e3, h.dtheta / kDeg) +
         (h.raised != 0 || h.tiltX != 0 || h.tiltY != 0
              ? fmt(", raised %.1f mm, tilted %.2f deg about x and %.2f deg about y", h.raised * 1e3, h.tiltX / kDeg, h.tiltY / kDeg)
              : std::string()));
  }
  switch (opt_.fault) {
    case FaultKind::BarcodeUnreadable: faultCountdown_ = 1 + static_cast<int>(faultRng_() % 12); break;  // 1..12 failed reads
    case FaultKind::Obstacle: faultCountdown_ = 1 + static_cast<int>(faultRng_() % 8); break;            // on the n-th drive
    case FaultKind::ModelNotFound: faultCountdown_ = 1 + static_cast<int>(faultRng_() % 10); break;      // the n-th device located
    case FaultKind::CanTimeout: faultCountdown_ = 1 + static_cast<int>(faultRng_() % 8); break;          // the n-th drive
    case FaultKind::TubeDropped: faultCountdown_ = 1 + static_cast<int>(faultRng_() % 20); break;        // the n-th move with a tube
    case FaultKind::ForceLimit: faultCountdown_ = 1; break;
    case FaultKind::LidStuck: faultCountdown_ = 1; break;
    default: break;
  }
  if (opt_.fault != FaultKind::None && opt_.fault != FaultKind::DeviceMoved)
    note(fmt("fault armed: %s (seed %llu, n = %d)", faultName(opt_.fault), static_cast<unsigned long long>(opt_.faultSeed), faultCountdown_));

  // --- arm
  model_ = std::make_unique<arm::ArmModel>(arm::pa10Model());
  world_ = std::make_unique<arm::SimWorld>();
  arm::SimConfig sc;
  sc.seed = opt_.seed;
  simArm_ = std::make_unique<arm::SimArm>(*model_, *world_, model_->park, sc);
  simArm_->setBrakes(true);
  simArm_->setGuard([this](const Eigen::Isometry3d& tcp, char* reason, std::size_t size) { return guardArm(tcp, reason, size); });
  arm::ControllerConfig cc;
  cc.dt = opt_.armDt;
  ctrl_ = std::make_unique<arm::ArmController>(*simArm_, simArm_->forceTorque(), simArm_->gripper(), *model_, cc);

  // --- barcode scanner: it sees the held tube in the window of the scanner nearest the tool
  scanner_ = std::make_unique<SimBarcodeScanner>(now_, [this] { return scannerView(); });
  if (opt_.fault == FaultKind::BarcodeUnreadable) scanner_->failNextReads(faultCountdown_);

  // --- platform, at the charger
  platform::SimConfig ps;
  ps.seed = static_cast<uint32_t>(opt_.seed);
  platform::PlatformConfig pc;
  pc.obstacleTimeout = opt_.obstacleTimeout;
  plat_ = std::make_unique<platform::DryRun>(*map_, ps, pc);
  platform::Pose2 start{1.0, 1.0, 0.0};
  stationDev_ = -1;
  for (std::size_t i = 0; i < devs_.size(); ++i)
    if (devs_[i].kind == "charger" && devs_[i].hasStation) {
      start = devs_[i].station;
      stationDev_ = static_cast<int>(i);
    }
  plat_->place(start);
  plat_->platform.onObstacle([this](const platform::ObstacleEvent& e) {
    const bool blocked = e.kind == platform::ObstacleEvent::Blocked;
    std::string text = blocked ? fmt("the platform stopped for an obstacle at %.2f m %.2f m; it waits up to %.0f s for the path to clear", e.pose.x, e.pose.y,
                                     opt_.obstacleTimeout)
                               : fmt("the obstacle at %.2f m %.2f m is gone: the platform drives on", e.pose.x, e.pose.y);
    note(text);
    notices_.push_back(std::move(text));
  });
  reported_ = truth_ = pose3(start);
  now_ = 0;
  act_ = Act::None;
  heldTube_ = held;
  if (held >= 0) {  // the parked arm's gripper closed on it, as a grasp leaves it
    const Eigen::Vector3d at = ctrl_->tcp().translation();
    world_->addObject(at, geometry(tubes_[held].cedex).diameter, 0.01);
    simArm_->gripper().command(true);
    for (int i = 0; i < 100000 && (i == 0 || simArm_->gripper().read().moving); ++i) simArm_->gripper().advance(opt_.armDt, at);
    note("tube " + tubes_[held].id + " is in the gripper at the start (" + inventoryOrigin() + ")");
  }
  ctrl_->senseGripper();  // the robot reads what its fingers hold, as at any start
  return true;
}

// ------------------------------------------------------------------------------------------ frames

bool SimRobot::sameStation(int a, int b) const {
  if (a < 0 || b < 0) return false;
  const Dev &x = devs_[a], &y = devs_[b];
  if (!x.hasStation || !y.hasStation) return false;
  return std::hypot(x.station.x - y.station.x, x.station.y - y.station.y) < 1e-3 && std::abs(wrap(x.station.phi - y.station.phi)) < 1e-3;
}

int SimRobot::atStation() const { return stationDev_; }

Eigen::Isometry3d SimRobot::deviceFrame(uint32_t device) {
  if (device >= devs_.size()) return Eigen::Isometry3d::Identity();
  const Dev& d = devs_[device];
  if (!d.hasStation) return d.base;
  return reported_.inverse() * pose3(d.station) * d.base;
}

Eigen::Isometry3d SimRobot::trueFrame(int dev) const {
  const Dev& d = devs_[dev];
  if (!d.hasStation) return d.base * d.hand;
  return truth_.inverse() * pose3(d.station) * d.base * d.hand;
}

Eigen::Isometry3d SimRobot::placePose(int dev, int place) const { return trueFrame(dev) * devs_[dev].places[place].grip; }

std::string SimRobot::where(int dev) const { return dev >= 0 ? devs_[dev].name : std::string("no device"); }

Eigen::Isometry3d SimRobot::toolPose() const { return ctrl_->tcp(); }

bool SimRobot::parked() const { return (ctrl_->joints() - model_->park).cwiseAbs().maxCoeff() < 0.05; }

bool SimRobot::brakesOn() const { return simArm_->brakesEngaged(); }
const arm::Gripper& SimRobot::gripper() const { return simArm_->gripper(); }

const std::vector<Snapshot>& SimRobot::snapshots() const {
  static const std::vector<Snapshot> none;
  return looks_ ? looks_->snapshots() : none;
}
robot::LabDevices& SimRobot::labDevices() { return labDevices_; }
bool SimRobot::platformMoving() const {
  return std::abs(plat_->sim.wheelSpeedLeft()) > 1e-3 || std::abs(plat_->sim.wheelSpeedRight()) > 1e-3;
}

double SimRobot::minJointMargin() const {
  double m = 1e9;
  for (const auto& r : armLog_) m = std::min(m, r.jointMargin);
  return m;
}

double SimRobot::parkJointMargin() const { return arm::jointLimitMargin(*model_, model_->park).margin; }
int SimRobot::parkJoint() const { return arm::jointLimitMargin(*model_, model_->park).joint + 1; }

Eigen::Vector3d SimRobot::lastTrueDeviation() const {
  platform::Deviation d = plat_->trueDeviation();
  return {d.dx, d.dy, d.dphi};
}

// ------------------------------------------------------------------------------------------ inventory

std::string SimRobot::inventoryOrigin() const { return opt_.inventory ? opt_.inventory->origin : std::string("the built-in inventory"); }

void SimRobot::forgetMeasured() {
  for (Dev& d : devs_) d.seen = false;
}

// Where the robot believes a device is: the camera's measurement since the platform stopped, else
// the device's frame from the reported platform pose. Never the simulation's truth.
Eigen::Isometry3d SimRobot::believedFrame(int dev) const {
  const Dev& d = devs_[dev];
  if (d.seen) return d.seenFrame;
  return d.hasStation ? reported_.inverse() * pose3(d.station) * d.base : d.base;
}

// The robot starts from the inventory the lab was stocked from: the same devices, places and
// tubes (a tube's index is the same in both).
void SimRobot::startTracking() {
  tracker_ = robot::SampleTracker{};
  for (const Dev& d : devs_) {
    const int dev = tracker_.addDevice(d.name, d.kind == "waste", d.declaredEmpty);
    for (const Place& p : d.places) tracker_.addPlace(dev, p.name, p.grip);
  }
  for (const Tube& t : tubes_) tracker_.addTube({t.id, t.cedex, t.barcode, t.content});
  for (std::size_t i = 0; i < devs_.size(); ++i)
    for (std::size_t p = 0; p < devs_[i].places.size(); ++p)
      if (devs_[i].places[p].tube >= 0) tracker_.stock(static_cast<int>(i), static_cast<int>(p), devs_[i].places[p].tube);
}

// Sample tracking: the robot's inventory follows what the robot did (a grasp the gripper felt, a
// release), at the places where it believes it did them.
void SimRobot::trackInventory(const std::string& kind) {
  const robot::Whereabouts here{[this](int dev) { return sameStation(dev, stationDev_); }, [this](int dev) { return believedFrame(dev); }};
  std::string why;
  const bool gripping = kind == "close" && tracker_.held() == robot::SampleTracker::kNone && ctrl_->grasped();
  const bool releasing = kind == "open" && tracker_.held() != robot::SampleTracker::kNone;
  if ((gripping && !tracker_.grasped(ctrl_->tcp(), here, why)) || (releasing && !tracker_.released(ctrl_->tcp(), here, why)))
    note("inventory: " + why + " at " + where(stationDev_));
}

std::string SimRobot::inventoryJson() const { return tracker_.json(); }

std::string SimRobot::inventoryReport() const {
  std::ostringstream o;
  int mismatches = 0;
  auto name = [this](int tube, const char* none) { return tube >= 0 ? tubes_[tube].id : std::string(none); };
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    const Dev& d = devs_[i];
    if (d.places.empty()) continue;
    int believed = 0, real = 0;
    for (std::size_t p = 0; p < d.places.size(); ++p) {
      believed += tracker_.at(static_cast<int>(i), static_cast<int>(p)) >= 0;
      real += d.places[p].tube >= 0;
    }
    o << "  " << d.name << ": " << believed << "/" << d.places.size() << " places full by the inventory" << (d.declaredEmpty ? " (declared empty)" : "");
    if (real != believed) o << ", " << real << " really";
    o << "\n";
    for (std::size_t p = 0; p < d.places.size(); ++p) {
      const int thought = tracker_.at(static_cast<int>(i), static_cast<int>(p));
      if (thought == d.places[p].tube) continue;
      ++mismatches;
      o << "    differs at " << d.places[p].name << ": the inventory says " << name(thought, "free") << ", it holds " << name(d.places[p].tube, "nothing")
        << "\n";
    }
  }
  o << "  gripper: " << name(tracker_.held(), "empty") << " by the inventory\n";
  o << "  " << mismatches << (mismatches == 1 ? " place differs" : " places differ") << " from the lab (" << inventoryOrigin() << ")\n";
  return o.str();
}

// ------------------------------------------------------------------------------------------ arm

// The controller plans on its worker thread; poll() starts the motion once the plan is in.
ActionStatus SimRobot::requestArm(const char* what, const Result<>& requested, ErrorText& err) {
  if (!requested) {
    err.format("%s", requested.error().message.c_str());
    return ActionStatus::Failed;
  }
  planKind_ = what;
  act_ = Act::Planning;
  return ActionStatus::Running;
}

void SimRobot::awaitWorkers() const {
  if (act_ == Act::Planning && ctrl_->planning()) ctrl_->awaitPlan();
  if (act_ == Act::Look) looks_->wait();
}

ActionStatus SimRobot::pollPlanning(double until, ErrorText& err) {
  const ActionStatus s = ctrl_->pollPlan();
  if (s == ActionStatus::Running && ctrl_->planning()) return s;
  if (s != ActionStatus::Running) {
    act_ = Act::None;
    err.format("%s", ctrl_->planFailure());
    return ActionStatus::Failed;
  }
  startArm(planKind_, Result<>{}, err);
  return stepArm(until, err);
}

ActionStatus SimRobot::startArm(const char* what, const Result<>& planned, ErrorText& err) {
  if (!planned) {
    err.format("%s", planned.error().message.c_str());
    return ActionStatus::Failed;
  }
  act_ = Act::Arm;
  motionKind_ = what;
  maxForce_ = 0;
  guardPeriods_ = 0;
  ArmMotionRecord r;
  r.start = now_;
  r.kind = what;
  r.device = where(stationDev_);
  // The gripper plans no path: the controller's margin is still the previous motion's.
  r.planned = std::string_view(what) != "open" && std::string_view(what) != "close";
  r.jointMargin = ctrl_->margin().jointMargin;
  r.joint = ctrl_->margin().joint;
  // Every approach starts and every retreat ends in the park pose: its margin is the park pose's
  // unless the path comes closer to a limit elsewhere.
  r.atPark = (r.kind == "retreat" || (r.kind == "approach" && parked())) && r.joint == parkJoint() &&
             std::abs(r.jointMargin - parkJointMargin()) < 1e-4;
  r.minManipulability = ctrl_->margin().minManipulability;
  armLog_.push_back(std::move(r));
  lastTcpSample_ = -1;
  // the tube-dropped fault strikes in the n-th move with a tube in the gripper
  if (opt_.fault == FaultKind::TubeDropped && heldTube_ >= 0 && faultCountdown_ > 0 && --faultCountdown_ == 0) faultArmed_ = true;
  return ActionStatus::Running;
}

ActionStatus SimRobot::armStart(ErrorText& err) {
  auto st = ctrl_->armStart();
  if (!st.ok()) {
    err.format("%s", st.error().message.c_str());
    return ActionStatus::Failed;
  }
  return ActionStatus::Succeeded;
}

ActionStatus SimRobot::armStop(ErrorText& err) {
  auto st = ctrl_->armStop();
  if (!st.ok()) {
    err.format("%s", st.error().message.c_str());
    return ActionStatus::Failed;
  }
  return ActionStatus::Succeeded;
}

ActionStatus SimRobot::beginApproach(const Eigen::Isometry3d& target, ErrorText& err) {
  return requestArm("approach", ctrl_->requestApproach(target), err);
}

ActionStatus SimRobot::beginRetreat(const Eigen::Isometry3d& from, ErrorText& err) {
  return requestArm("retreat", ctrl_->requestRetreat(from), err);
}

ActionStatus SimRobot::beginMove(const Eigen::Isometry3d& target, bool jointSpace, ErrorText& err) {
  lidMotion_ = 0;
  // A hooked fridge lid slides along with a move from its handle to the handle's other end.
  const int s = stationDev_;
  if (!jointSpace) {
    for (std::size_t i = 0; i < devs_.size(); ++i) {
      Dev& d = devs_[i];
      if (d.kind != "fridge" || !d.hasFrame("lid") || !sameStation(static_cast<int>(i), s)) continue;
      const Eigen::Isometry3d handle = trueFrame(static_cast<int>(i)) * d.frames["lid"] * translation(0, -d.slide, 0);
      const Eigen::Isometry3d e = handle.inverse() * ctrl_->tcp();
      if (e.translation().norm() > 0.004) continue;  // not at the handle
      const Eigen::Isometry3d t = handle.inverse() * target;
      if (std::abs(t.translation().z()) < 0.004 && std::abs(t.translation().x()) < 0.004 && std::abs(t.translation().y()) > 0.01) {
        lidDev_ = static_cast<int>(i);
        lidMotion_ = t.translation().y() < 0 ? 2 : -2;  // along -y opens
      }
    }
  }
  auto st = jointSpace ? ctrl_->requestMovej(target) : ctrl_->requestMove(target);
  return requestArm(jointSpace ? "movej" : "move", st, err);
}

ActionStatus SimRobot::beginCircle(const Eigen::Isometry3d& start, const Eigen::Isometry3d& via, const Eigen::Isometry3d& end, ErrorText& err) {
  const double off = (ctrl_->tcp().translation() - start.translation()).norm();
  if (off > 0.002) {
    err.format("circle: the arm is %.1f mm from the arc's start (move there first)", off * 1e3);
    return ActionStatus::Failed;
  }
  lidMotion_ = 0;
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    Dev& d = devs_[i];
    if (d.kind != "centrifuge" || !d.hasFrame("lid") || !sameStation(static_cast<int>(i), stationDev_)) continue;
    const Eigen::Isometry3d handle = trueFrame(static_cast<int>(i)) * d.frames["lid"];
    const double hooked = (handle.inverse() * ctrl_->tcp()).translation().norm();
    const double endsAt = (handle.inverse() * end).translation().norm();
    if (!d.lidOpen && hooked < 0.004) {
      settle();
      if (d.running || now_ < d.runStop + kRotorRunDown) {
        err.format("circle: the centrifuge lid is locked while the rotor turns (%s, %.0f s since the stop button)",
                   d.running ? "running" : "running down", now_ - d.runStop);
        return ActionStatus::Failed;
      }
      lidDev_ = static_cast<int>(i);
      lidMotion_ = 1;
    } else if (d.lidOpen && endsAt < 0.004) {
      lidDev_ = static_cast<int>(i);
      lidMotion_ = -1;
    }
  }
  return requestArm("circle", ctrl_->requestCircle(via, end), err);
}

ActionStatus SimRobot::beginForceMove(const Eigen::Isometry3d& target, const ForceSpec* ctrl, const ForceSpec* abort, ErrorText& err) {
  const ForceSpec f = ForceSpec::combine(ctrl, abort);
  // What the tool meets: a seat under the held tube, a button, or nothing.
  world_->planes.clear();
  pressing_ = false;
  pressDev_ = -1;
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    if (!sameStation(static_cast<int>(i), stationDev_)) continue;
    Dev& d = devs_[i];
    if (heldTube_ >= 0)
      for (std::size_t p = 0; p < d.places.size(); ++p) {
        const Eigen::Isometry3d g = placePose(static_cast<int>(i), static_cast<int>(p));
        if (lateral(g.inverse() * target) < 0.004) world_->addPlane(g.translation(), -g.linear().col(2));
      }
    if (d.hasFrame("button")) {
      const Eigen::Isometry3d b = trueFrame(static_cast<int>(i)) * d.frames["button"];
      if (lateral(b.inverse() * target) < 0.008) {
        world_->addPlane(b.translation(), -b.linear().col(2));
        pressing_ = true;
        pressDev_ = static_cast<int>(i);
      }
    }
  }
  if (opt_.fault == FaultKind::ForceLimit && !ctrl && faultCountdown_ > 0 && --faultCountdown_ == 0) {
    // something in the way, 10 mm before the target
    const Eigen::Isometry3d early = target * translation(0, 0, -0.010);
    world_->addPlane(early.translation(), -target.linear().col(2));
    note("fault: an obstacle lies 10 mm before the target of the force-guarded move at " + where(stationDev_));
  }
  return requestArm("fmove", ctrl_->requestFmove(f, target), err);
}

ActionStatus SimRobot::beginGripper(bool close, ErrorText& err) {
  world_->objects.clear();
  if (close && heldTube_ < 0) {
    const Eigen::Isometry3d tcp = ctrl_->tcp();
    for (std::size_t i = 0; i < devs_.size(); ++i) {
      if (!sameStation(static_cast<int>(i), stationDev_)) continue;
      for (std::size_t p = 0; p < devs_[i].places.size(); ++p) {
        const int t = devs_[i].places[p].tube;
        if (t < 0) continue;
        const Eigen::Isometry3d e = placePose(static_cast<int>(i), static_cast<int>(p)).inverse() * tcp;
        const double lat = lateral(e), dz = std::abs(e.translation().z());
        if (lat <= kGraspTolerance && dz <= 0.004) {
          world_->addObject(tcp.translation(), geometry(tubes_[t].cedex).diameter, 0.01);
        } else if (lat < 0.006 && dz < 0.02) {
          err.format("close: collision: the fingers closed %.1f mm off the axis and %.1f mm off the grip height of tube %s in %s %s "
                     "(they need <= %.1f mm)",
                     lat * 1e3, dz * 1e3, tubes_[t].id.c_str(), devs_[i].name.c_str(), devs_[i].places[p].name.c_str(), kGraspTolerance * 1e3);
          return ActionStatus::Failed;
        }
      }
    }
  }
  auto st = ctrl_->startGripper(close);
  return startArm(close ? "close" : "open", st, err);
}

ActionStatus SimRobot::pushSpeed(double scale, ErrorText& err) {
  auto st = ctrl_->speed().push(scale);
  if (!st.ok()) {
    err.format("%s", st.error().message.c_str());
    return ActionStatus::Failed;
  }
  return ActionStatus::Succeeded;
}

ActionStatus SimRobot::popSpeed(ErrorText& err) {
  auto st = ctrl_->speed().pop();
  if (!st.ok()) {
    err.format("%s", st.error().message.c_str());
    return ActionStatus::Failed;
  }
  return ActionStatus::Succeeded;
}

// Physical checks along an arm motion: a held tube entering a place, the needle entering a tube.
bool SimRobot::checkMotion(const Eigen::Isometry3d& tcp, std::string& why) {
  if (faultArmed_ && heldTube_ >= 0 && now_ - armLog_.back().start > 0.3) {
    // the tube slips out: the fingers close on nothing, which the robot's gripper reading tells it
    faultArmed_ = false;
    Tube& t = tubes_[heldTube_];
    t.dropped = true;
    heldTube_ = -1;
    world_->objects.clear();
    simArm_->gripper().slip();
    note(fmt("fault: tube %s slipped out of the gripper at %s", t.id.c_str(), where(stationDev_).c_str()));
    return true;
  }
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    if (!sameStation(static_cast<int>(i), stationDev_)) continue;
    Dev& d = devs_[i];
    for (std::size_t p = 0; p < d.places.size(); ++p) {
      const Eigen::Isometry3d e = placePose(static_cast<int>(i), static_cast<int>(p)).inverse() * tcp;
      const double lat = lateral(e), z = e.translation().z();
      if (heldTube_ >= 0) {
        const double depth = std::min(0.03, geometry(tubes_[heldTube_].cedex).below);
        if (z > -depth && lat < 0.006) {  // the tube's lower end is in the place's opening
          if (d.places[p].tube >= 0) {
            why = fmt("collision: tube %s hit tube %s standing in %s %s", tubes_[heldTube_].id.c_str(), tubes_[d.places[p].tube].id.c_str(),
                      d.name.c_str(), d.places[p].name.c_str());
            return false;
          }
          if ((d.kind == "centrifuge" && !d.lidOpen) || (d.kind == "fridge" && !d.lidOpen)) {
            why = fmt("collision: tube %s hit the closed lid of %s", tubes_[heldTube_].id.c_str(), d.name.c_str());
            return false;
          }
          if (lat > d.clearance) {
            why = fmt("collision: tube %s entered %s %s %.2f mm off its axis (the device allows %.2f mm)", tubes_[heldTube_].id.c_str(),
                      d.name.c_str(), d.places[p].name.c_str(), lat * 1e3, d.clearance * 1e3);
            return false;
          }
          if (z > 0.004) {
            why = fmt("collision: tube %s pushed %.1f mm into the bottom of %s %s", tubes_[heldTube_].id.c_str(), z * 1e3, d.name.c_str(),
                      d.places[p].name.c_str());
            return false;
          }
        }
      } else if (d.places[p].tube >= 0 && simArm_->gripper().read().width > 0.03) {
        if (z > -0.015 && lat < 0.006 && lat > kFingerClearance) {
          why = fmt("collision: the open fingers hit tube %s in %s %s (%.1f mm off its axis, they allow %.1f mm)",
                    tubes_[d.places[p].tube].id.c_str(), d.name.c_str(), d.places[p].name.c_str(), lat * 1e3, kFingerClearance * 1e3);
          return false;
        }
      }
    }
    if (d.kind == "pipette" && d.hasFrame("needle") && heldTube_ >= 0) {
      const Eigen::Vector3d tip = tcp.inverse() * (trueFrame(static_cast<int>(i)) * d.frames["needle"]).translation();
      const TubeGeometry g = geometry(tubes_[heldTube_].cedex);
      const double lat = std::hypot(tip.x(), tip.y());
      // the tip within the tube's cross-section and height, off its axis: it meets the rim or the wall
      if (tip.z() > -g.top && tip.z() < g.below && lat < g.diameter / 2 + 0.001 && lat > std::min(d.clearance, g.diameter / 2 - 0.001)) {
        why = fmt("collision: the pipette needle hit the rim of tube %s (%.2f mm off its axis, allowed %.2f mm)", tubes_[heldTube_].id.c_str(),
                  lat * 1e3, std::min(d.clearance, g.diameter / 2 - 0.001) * 1e3);
        return false;
      }
    }
  }
  if (lidMotion_ == 1 && opt_.fault == FaultKind::LidStuck && faultCountdown_ > 0 && now_ - armLog_.back().start > 0.2) {
    faultCountdown_ = 0;
    why = fmt("the lid of %s does not open: stuck (the hook met more than 40 N after 2 mm)", where(lidDev_).c_str());
    note("fault: " + why);
    return false;
  }
  return true;
}

// Device state changes when an arm motion has ended.
void SimRobot::afterMotion() {
  const Eigen::Isometry3d tcp = ctrl_->tcp();
  const std::string& kind = motionKind_;
  trackInventory(kind);
  if (kind == "close" && heldTube_ < 0 && ctrl_->grasped()) {
    for (std::size_t i = 0; i < devs_.size() && heldTube_ < 0; ++i) {
      if (!sameStation(static_cast<int>(i), stationDev_)) continue;
      for (std::size_t p = 0; p < devs_[i].places.size(); ++p) {
        const int t = devs_[i].places[p].tube;
        if (t < 0 || lateral(placePose(static_cast<int>(i), static_cast<int>(p)).inverse() * tcp) > kGraspTolerance) continue;
        heldTube_ = t;
        devs_[i].places[p].tube = -1;
        tubes_[t].dev = tubes_[t].place = -1;
        tubes_[t].labelAngle = std::uniform_real_distribution<double>(-std::numbers::pi, std::numbers::pi)(rng_);
        if (devs_[i].kind == "cedex" && devs_[i].measured == t) devs_[i].measured = -1;
        note("gripped tube " + tubes_[t].id + " in " + devs_[i].name + " " + devs_[i].places[p].name);
        break;
      }
    }
  }
  if (kind == "open" && heldTube_ >= 0) {
    Tube& tube = tubes_[heldTube_];
    bool done = false;
    for (std::size_t i = 0; i < devs_.size() && !done; ++i) {
      if (!sameStation(static_cast<int>(i), stationDev_)) continue;
      Dev& d = devs_[i];
      for (std::size_t p = 0; p < d.places.size() && !done; ++p) {
        const Eigen::Isometry3d e = placePose(static_cast<int>(i), static_cast<int>(p)).inverse() * tcp;
        if (d.places[p].tube < 0 && lateral(e) <= d.clearance && std::abs(e.translation().z()) < 0.004) {
          d.places[p].tube = heldTube_;
          tube.dev = static_cast<int>(i);
          tube.place = static_cast<int>(p);
          if (d.kind == "fridge") sample_.fridgePlace = d.name + " " + d.places[p].name;
          note("put tube " + tube.id + " into " + d.name + " " + d.places[p].name);
          done = true;
        }
      }
      if (!done && d.kind == "waste" && d.hasFrame("drop")) {
        const Eigen::Isometry3d e = (trueFrame(static_cast<int>(i)) * d.frames["drop"]).inverse() * tcp;
        if (lateral(e) <= d.window / 2 && std::abs(e.translation().z()) < 0.1) {
          tube.disposed = true;
          note("dropped tube " + tube.id + " into " + d.name);
          done = true;
        }
      }
    }
    if (!done) {
      tube.dropped = true;
      pendingFailure_ = fmt("open: tube %s was released over no free place at %s: it fell", tube.id.c_str(), where(stationDev_).c_str());
    }
    heldTube_ = -1;
    world_->objects.clear();
  }
  // lids
  if (lidMotion_ != 0 && lidDev_ >= 0) {
    Dev& d = devs_[lidDev_];
    if (lidMotion_ == 1) d.lidOpen = true;
    if (lidMotion_ == -1) d.lidOpen = false;
    if (std::abs(lidMotion_) == 2) {
      const Eigen::Isometry3d closed = trueFrame(lidDev_) * d.frames["lid"];
      d.slide = std::max(0.0, -(closed.inverse() * tcp).translation().y());
      d.lidOpen = d.slide > 0.11;
    }
  }
  lidMotion_ = 0;
  // buttons
  if (pressing_ && pressDev_ >= 0 && maxForce_ >= 3.0) {
    Dev& d = devs_[pressDev_];
    if (d.kind == "centrifuge") {
      const int t = d.places.empty() ? -1 : d.places[0].tube;
      settle();
      if (!d.running && t >= 0 && tubes_[t].spun > 0) {
        note("centrifuge: the run had already ended");
      } else if (d.running) {
        d.running = false;
        d.runStop = now_;
        if (t >= 0) {
          tubes_[t].spun += now_ - d.runStart;
          if (tubes_[t].content == "sample") {
            sample_.spunSeconds = tubes_[t].spun;
            if (tubes_[t].spun >= 0.5 * d.runtime) {
              tubes_[t].content = "spun";
              labDevices_.reportAtPlace(pressDev_, 0, "spun");
            }
          }
        }
        note(fmt("centrifuge stopped after %.0f s", now_ - d.runStart));
      } else if (d.lidOpen) {
        note("centrifuge: start refused, the lid is open");
      } else {
        d.running = true;
        d.runStart = now_;
        note(fmt("centrifuge started (%.0f s run)", d.runtime));
      }
    } else if (d.kind == "cedex") {
      const int t = d.places.empty() ? -1 : d.places[0].tube;
      if (t >= 0) {
        d.measured = t;
        d.runStart = now_;
        note("CEDEX measuring tube " + tubes_[t].id);
      }
    }
  }
  pressing_ = false;
  world_->planes.clear();
  // the sampler fills a tube seated in it; the pipette transfers when a tube leaves the needle
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    Dev& d = devs_[i];
    if (!sameStation(static_cast<int>(i), stationDev_)) continue;
    if (d.kind == "sampler" && !d.places.empty()) {
      const Eigen::Isometry3d e = placePose(static_cast<int>(i), 0).inverse() * tcp;
      const bool seated = heldTube_ >= 0 && lateral(e) <= d.clearance && std::abs(e.translation().z()) < 0.003;
      if (seated && d.seatedSince < 0) d.seatedSince = now_;
      if (!seated && d.seatedSince >= 0) {
        if (heldTube_ >= 0 && now_ - d.seatedSince >= d.runtime && tubes_[heldTube_].content.empty()) {
          tubes_[heldTube_].content = "sample";
          labDevices_.reportHeld(static_cast<int>(i), "sample");
          sample_.sampleTube = tubes_[heldTube_].id;
          sample_.sampled = true;
          note("sampler filled tube " + tubes_[heldTube_].id);
        } else if (heldTube_ >= 0) {
          note(fmt("sampler: tube left after %.1f s, not filled (needs %.1f s)", now_ - d.seatedSince, d.runtime));
        }
        d.seatedSince = -1;
      }
    }
    if (d.kind == "pipette" && d.hasFrame("needle")) {
      double depth = -1;
      if (heldTube_ >= 0) {
        const Eigen::Vector3d tip = tcp.inverse() * (trueFrame(static_cast<int>(i)) * d.frames["needle"]).translation();
        if (std::hypot(tip.x(), tip.y()) < 0.005) depth = tip.z() + geometry(tubes_[heldTube_].cedex).top;
      }
      if (depth >= 0.01 && d.needleTube < 0) d.needleTube = heldTube_;
      if (depth < 0 && d.needleTube >= 0) {
        Tube& t = tubes_[d.needleTube];
        if (d.pipette.empty() && (t.content == "sample" || t.content == "spun")) {
          d.pipette = t.content == "sample" ? "sample" : "supernatant";
          note("pipette took " + d.pipette + " from tube " + t.id);
        } else if (!d.pipette.empty() && t.content.empty()) {
          t.content = d.pipette;
          labDevices_.reportHeld(static_cast<int>(i), d.pipette);
          if (t.cedex) sample_.cedexTube = t.id;
          note("pipette gave " + d.pipette + " to tube " + t.id);
          d.pipette.clear();
        }
        d.needleTube = -1;
      }
    }
  }
  readDeviceReports();
}

// The robot's side learns what the devices did to its tubes through robot::LabDevices only.
void SimRobot::readDeviceReports() {
  robot::DeviceReport r;
  while (labDevices().nextReport(r)) tracker_.apply(r);
}

ActionStatus SimRobot::stepArm(double until, ErrorText& err) {
  const double dt = opt_.armDt;
  while (now_ < until) {
    ActionStatus st = ctrl_->step();
    now_ += dt;
    if (opt_.record && now_ - lastTcpSample_ >= 0.02) {
      armLog_.back().tcp.push_back(ctrl_->tcp().translation());
      lastTcpSample_ = now_;
    }
    if (st == ActionStatus::Running) continue;
    armLog_.back().end = now_;
    act_ = Act::None;
    if (st == ActionStatus::Failed) {
      // a tube the gripper no longer holds fell: it is in no place the robot knows
      if (tracker_.held() != robot::SampleTracker::kNone && !gripper().read().grasped) tracker_.lost();
      err.format("%s (the arm at %s)", ctrl_->message(), where(stationDev_).c_str());
      return ActionStatus::Failed;
    }
    afterMotion();
    if (!pendingFailure_.empty()) {
      err.format("%s", pendingFailure_.c_str());
      pendingFailure_.clear();
      return ActionStatus::Failed;
    }
    return ActionStatus::Succeeded;
  }
  return ActionStatus::Running;
}

// The lab's physics behind the arm backend, at the end of every control period: the largest true
// force of the motion (a button pressed), and every 5 periods the checks of checkMotion, whose
// failure is a collision the arm's protective stop answers.
bool SimRobot::guardArm(const Eigen::Isometry3d& tcp, char* why, std::size_t size) {
  const bool moving = act_ == Act::Arm || (act_ == Act::Barcode && barcodePhase_ == 1);
  if (!moving) return true;
  maxForce_ = std::max(maxForce_, simArm_->trueWrench().head<3>().norm());
  if (++guardPeriods_ % 5 != 0) return true;
  std::string collision;  // composed only when there is one
  if (checkMotion(tcp, collision)) return true;
  copyText(collision, why, size);
  return false;
}

// ------------------------------------------------------------------------------------------ vision

// The device the camera looks at (its labels nearest the optical axis), and where they are
// relative to the taught pose (identity when centred).
int SimRobot::visibleDevice(Eigen::Isometry3d& residual) const {
  const Eigen::Isometry3d tcp = ctrl_->tcp();
  int best = -1;
  double bestDist = 0.06;
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    if (!cameras_[i] || !devs_[i].hasBase || !sameStation(static_cast<int>(i), stationDev_)) continue;
    const Eigen::Isometry3d e = tcp.inverse() * trueFrame(static_cast<int>(i)) * translation(0, 0, -kCamHeight);
    const double dist = e.translation().norm();
    if (dist < bestDist && Eigen::AngleAxisd(e.linear()).angle() < 25 * kDeg) {
      bestDist = dist;
      best = static_cast<int>(i);
      residual = e;
    }
  }
  return best;
}

// What the camera at the tool sees when a look is handed over (the simulation's truth, asked by
// SimToolCamera only): the device in view, where it truly is, its rack slots, the model fault.
CameraScene SimRobot::cameraScene() {
  CameraScene s;
  s.device = visibleDevice(s.residual);
  if (s.device >= 0 && devs_[s.device].kind == "rack" && cameras_[s.device])
    for (std::size_t p = 0; p < devs_[s.device].places.size(); ++p) cameras_[s.device]->setSlotFull(p, devs_[s.device].places[p].tube >= 0);
  if (opt_.fault == FaultKind::ModelNotFound && faultCountdown_ > 0 && lookModel_ && s.device >= 0) {
    // the labels of the device located first at the n-th stop are covered, for that look
    const int stop = static_cast<int>(driveLog_.size());
    if (lookStop_ != stop) {
      lookStop_ = stop;
      if (--faultCountdown_ == 0) {
        s.covered = true;
        note("fault: the labels of " + where(s.device) + " are covered");
      }
    }
  }
  return s;
}

// A look is handed to the robot's vision (robot::Looks, on its worker: no simulated time passes
// there, the frame's time is taken here) and collected by poll(); a model look tells the robot
// where the device is.
ActionStatus SimRobot::startLook(ActionStatus begun) {
  if (begun != ActionStatus::Running) return begun;
  now_ += kLookTime;
  act_ = Act::Look;
  return begun;
}

ActionStatus SimRobot::finishLook(ErrorText& err) {
  const ActionStatus st = looks_->poll(now_, err);
  if (st == ActionStatus::Running) return st;
  act_ = Act::None;
  if (st == ActionStatus::Succeeded && lookModel_) {
    // The robot now knows where the device is (its inventory's places follow it): the tool at the
    // look, the displacement seen, and back up from the viewing height to the labels.
    devs_[lookDev_].seenFrame = ctrl_->tcp() * lookOut_->pose * translation(0, 0, kCamHeight);
    devs_[lookDev_].seen = true;
  }
  return st;
}

ActionStatus SimRobot::lookForModel(uint32_t device, builtins::Displacement& out, ErrorText& err) {
  const Dev& want = devs_[device];
  if (!looks_->knowsModel(want.model)) {
    err.format("centermodel: device '%s' has no vision model '%s' in %s", want.name.c_str(), want.model.c_str(), opt_.modelDir.c_str());
    return ActionStatus::Failed;
  }
  lookDev_ = static_cast<int>(device);
  lookModel_ = true;
  lookOut_ = &out;
  return startLook(looks_->beginModel(want.name, want.model, out, err));
}

ActionStatus SimRobot::lookForRegion(uint32_t color, builtins::Displacement& out, ErrorText& err) {
  lookModel_ = false;
  const std::string_view station = stationDev_ >= 0 ? std::string_view(devs_[stationDev_].name) : std::string_view("nowhere");
  return startLook(looks_->beginRegion(prog_->colors[color].name, station, out, err));
}

ActionStatus SimRobot::lookForSlot(uint32_t device, bool full, builtins::Displacement& out, ErrorText& err) {
  Dev& d = devs_[device];
  lookModel_ = false;
  if (full && !d.places.empty() && tracker_.holdsNone(static_cast<int>(device))) {
    err.format("selectslot %s FULL: %s holds no tube by the inventory (%s)%s", d.name.c_str(), d.name.c_str(), inventoryOrigin().c_str(),
               d.declaredEmpty ? ", which declares it empty" : "");
    return ActionStatus::Failed;
  }
  if (d.kind == "rack" && looks_->knowsModel(d.model)) {  // the camera sees which slots hold a tube
    lookDev_ = static_cast<int>(device);
    return startLook(looks_->beginSlot(d.name, d.model, full, out, err));
  }
  // Places the camera cannot see (under a lid): the robot's inventory says which are free or full,
  // the device block where they are in the device's frame; the scripts compose that with the frame
  // they measured (dev * d * s * grip). Nothing here asks where the device truly is.
  const Eigen::Isometry3d grip = d.hasFrame("grip") ? d.frames["grip"] : Eigen::Isometry3d::Identity();
  now_ += kLookTime;  // the camera looked, at the closed lid
  if (const int p = tracker_.firstPlace(static_cast<int>(device), full); p != robot::SampleTracker::kNone) {
    out.pose = planarPart(tracker_.placeGrip(static_cast<int>(device), p) * grip.inverse());
    return ActionStatus::Succeeded;
  }
  err.format("selectslot: %s has no %s place by the inventory (%s; %zu places)", d.name.c_str(), full ? "full" : "free",
             inventoryOrigin().c_str(), d.places.size());
  return ActionStatus::Failed;
}

// ------------------------------------------------------------------------------------------ platform

ActionStatus SimRobot::beginDriveTo(uint32_t device, ErrorText& err) {
  const Dev& d = devs_[device];
  if (!d.hasStation) {
    err.format("mobile move: device '%s' has no station", d.name.c_str());
    return ActionStatus::Failed;
  }
  if (ctrl_->busy() || !parked()) {
    err.format("mobile move %s: the arm is not in its park position (arm retreat first)", d.name.c_str());
    return ActionStatus::Failed;
  }
  for (const Dev& c : devs_)
    if (c.kind == "charger" && c.docked) {
      err.format("mobile move %s: the platform is docked at %s (back off with mobile forward first)", d.name.c_str(), c.name.c_str());
      return ActionStatus::Failed;
    }
  auto st = plat_->platform.startMove(d.name);
  if (!st) {
    err.format("mobile move %s: %s", d.name.c_str(), st.error().message.c_str());
    return ActionStatus::Failed;
  }
  PlatformRecord r;
  r.start = now_;
  r.target = d.name;
  for (const auto& p : plat_->platform.path().points) r.path.emplace_back(p.x(), p.y());
  driveLog_.push_back(std::move(r));
  forgetMeasured();
  stationDev_ = -1;
  actEnd_ = static_cast<double>(device);
  act_ = Act::Platform;
  // drive faults
  if ((opt_.fault == FaultKind::Obstacle || opt_.fault == FaultKind::CanTimeout) && faultCountdown_ > 0 && --faultCountdown_ == 0)
    faultArmed_ = true;
  if (faultArmed_ && opt_.fault == FaultKind::Obstacle) {
    faultArmed_ = false;
    const auto& pts = plat_->platform.path().points;
    if (pts.size() >= 2) {
      const Eigen::Vector2d a = pts[0], b = pts[1];
      const double len = (b - a).norm();
      const Eigen::Vector2d at = a + (b - a) * std::min(1.0, 1.2 / std::max(len, 1e-6));
      obstacleId_ = plat_->sim.addObstacle(at, 0.2);
      const double hold = 5 + static_cast<double>(faultRng_() % 36);  // 5..40 s
      obstacleUntil_ = now_ + hold;
      note(fmt("fault: a person stands on the path to %s at %.2f m %.2f m for %.0f s", d.name.c_str(), at.x(), at.y(), hold));
    }
  }
  return ActionStatus::Running;
}

ActionStatus SimRobot::beginDriveForward(double distance, ErrorText& err) {
  if (ctrl_->busy() || !parked()) {
    err.set("mobile forward: the arm is not in its park position (arm retreat first)");
    return ActionStatus::Failed;
  }
  auto st = plat_->platform.startForward(distance);
  if (!st) {
    err.format("mobile forward %.3f m: %s", distance, st.error().message.c_str());
    return ActionStatus::Failed;
  }
  PlatformRecord r;
  r.start = now_;
  r.target = fmt("forward %.2f m", distance);
  for (const auto& p : plat_->platform.path().points) r.path.emplace_back(p.x(), p.y());
  driveLog_.push_back(std::move(r));
  for (Dev& c : devs_)
    if (c.kind == "charger" && c.docked && distance < 0) {
      c.docked = false;
      note("undocked from " + c.name);
    }
  forgetMeasured();
  stationDev_ = -1;
  actEnd_ = -1;
  act_ = Act::Platform;
  return ActionStatus::Running;
}

ActionStatus SimRobot::stepPlatform(double until, ErrorText& err) {
  const double dt = opt_.platformDt;
  PlatformRecord& rec = driveLog_.back();
  int n = 0;
  while (now_ < until) {
    ActionStatus st = plat_->step(dt);
    now_ += dt;
    if (obstacleId_ >= 0 && now_ >= obstacleUntil_) {
      plat_->sim.removeObstacle(obstacleId_);
      obstacleId_ = -1;
      note("the person on the path stepped away");
    }
    if (faultArmed_ && opt_.fault == FaultKind::CanTimeout && now_ - rec.start > 2.0) {
      faultArmed_ = false;
      canMuted_ = true;
      plat_->bus.mute(platform::can::kOdometry, true);
      note("fault: odometry CAN frames (id 0x181) stop arriving");
    }
    if (opt_.record && ++n % 10 == 0) {
      rec.truth.emplace_back(plat_->sim.truth().x, plat_->sim.truth().y);
      rec.estimate.emplace_back(plat_->platform.pose().x, plat_->platform.pose().y);
    }
    if (st == ActionStatus::Running) continue;
    rec.end = now_;
    act_ = Act::None;
    if (canMuted_) {
      plat_->bus.mute(platform::can::kOdometry, false);
      canMuted_ = false;
    }
    if (st == ActionStatus::Failed)  // come to rest: the drive stops itself without commands
      for (int i = 0; i < 200 && platformMoving(); ++i) {
        plat_->step(dt);
        now_ += dt;
      }
    if (obstacleId_ >= 0) {
      plat_->sim.removeObstacle(obstacleId_);
      obstacleId_ = -1;
    }
    truth_ = pose3(plat_->sim.truth());
    if (st == ActionStatus::Failed) {
      reported_ = pose3(plat_->platform.pose());
      err.format("mobile %s%s: %s; the platform stopped at %.2f m %.2f m", actEnd_ >= 0 ? "move " : "", rec.target.c_str(), plat_->platform.failure(), plat_->platform.pose().x,
                 plat_->platform.pose().y);
      return ActionStatus::Failed;
    }
    if (actEnd_ >= 0) {
      const platform::Deviation& dev = plat_->platform.deviation();
      reported_ = pose3(dev.estimate);
      rec.dx = dev.dx;
      rec.dy = dev.dy;
      rec.dphi = dev.dphi;
      stationDev_ = static_cast<int>(actEnd_);
      Dev& d = devs_[stationDev_];
      if (d.kind == "charger") {
        const platform::Deviation t = plat_->trueDeviation();
        if (std::hypot(t.dx, t.dy) > 0.02 || std::abs(t.dphi) > 2 * kDeg) {
          err.format("mobile move %s: the charging contacts did not close (%.1f mm, %.2f deg off the dock)", d.name.c_str(),
                     std::hypot(t.dx, t.dy) * 1e3, t.dphi / kDeg);
          return ActionStatus::Failed;
        }
        d.docked = true;
      }
    } else {
      reported_ = pose3(plat_->platform.pose());
    }
    return ActionStatus::Succeeded;
  }
  return ActionStatus::Running;
}

// ------------------------------------------------------------------------------------------ extras

ActionStatus SimRobot::beginWait(double seconds, ErrorText&) {
  act_ = Act::Wait;
  actEnd_ = now_ + seconds;
  return ActionStatus::Running;
}

ActionStatus SimRobot::beginReadBarcode(uint32_t device, ErrorText& err) {
  const Dev& d = devs_[device];
  if (d.kind != "scanner" || !d.hasFrame("window")) {
    err.format("readbarcode: %s is not a barcode scanner with a window frame", d.name.c_str());
    return ActionStatus::Failed;
  }
  if (!ctrl_->grasped()) {
    err.format("readbarcode %s: the gripper holds no tube", d.name.c_str());
    return ActionStatus::Failed;
  }
  barcodeDev_ = static_cast<int>(device);
  barcodeStart_ = ctrl_->tcp();
  barcodeTries_ = 0;
  barcodePhase_ = 0;
  scanner_->trigger();
  act_ = Act::Barcode;
  return ActionStatus::Running;
}

// What the window of the scanner nearest the tool shows: the held tube, its label, where it is.
// The physical scanner at the tube reads it, whichever device the script named: the robot has one
// barcode backend, as the real robot has one scanner.
ScannerView SimRobot::scannerView() const {
  ScannerView v;
  if (heldTube_ < 0) return v;
  const Eigen::Isometry3d tcp = ctrl_->tcp();
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    const Dev& d = devs_[i];
    if (d.kind != "scanner" || !d.hasFrame("window") || !sameStation(static_cast<int>(i), stationDev_)) continue;
    const Eigen::Isometry3d e = (trueFrame(static_cast<int>(i)) * d.frames.at("window")).inverse() * tcp;
    if (e.translation().norm() >= nearest) continue;
    nearest = e.translation().norm();
    const Tube& t = tubes_[heldTube_];
    v.tube = true;
    v.labelled = t.barcode;
    copyText(t.id, v.code, sizeof v.code);
    v.lateral = lateral(e);
    v.height = e.translation().z();
    v.facing = wrap(t.labelAngle + yaw(e));
    v.window = d.window;
  }
  return v;
}

// What the simulated scanner saw at its last read, as the lab's truth, for the dry run's events.
void SimRobot::noteBarcodeView(const char* what) {
  const ScannerView& v = scanner_->lastView();
  note(fmt("scanner %s: tube %s (%s, label %.0f deg from the window, %.1f mm off)", what, v.code, v.labelled ? "labelled" : "no label",
           v.facing / kDeg, v.lateral * 1e3));
}

// Reads through the barcode backend: trigger, wait for its answer, and after a no-read turn the
// tube to the next orientation and trigger again, up to kBarcodeTries reads.
ActionStatus SimRobot::stepBarcode(double until, ErrorText& err) {
  using Read = robot::BarcodeScanner::Read;
  if (barcodePhase_ == 1) {  // turning the tube
    ActionStatus s = stepArm(until, err);
    if (s != ActionStatus::Succeeded) return s;
    act_ = Act::Barcode;
    barcodePhase_ = 0;
    scanner_->trigger();
    return ActionStatus::Running;
  }
  const Dev& d = devs_[barcodeDev_];
  char code[64];
  Read read;
  // the scanner answers in its own time; the simulated clock runs in control periods meanwhile
  while ((read = scanner_->poll(code, sizeof code)) == Read::Pending) {
    if (now_ >= until) return ActionStatus::Running;
    now_ = std::min(until, now_ + opt_.platformDt);
  }
  ++barcodeTries_;
  if (read == Read::Fault) {
    char why[160];
    scanner_->healthDetail(why, sizeof why);
    act_ = Act::None;
    err.format("readbarcode %s: the scanner fails: %s", d.name.c_str(), why);
    return ActionStatus::Failed;
  }
  if (read == Read::Code) {
    sample_.supernatantTube = code;
    sample_.barcodeRead = true;
    scans_.push_back({now_, d.name, code, heldTube_ >= 0 ? tubes_[heldTube_].content : std::string(), barcodeTries_});
    note(fmt("scanner read %s after %d tries", code, barcodeTries_));
    act_ = Act::None;
    return ActionStatus::Succeeded;
  }
  if (scanner_->lastSpoiled())
    note(fmt("fault: the scanner failed to read tube %s (%d more)", scanner_->lastView().code, scanner_->failuresLeft()));
  if (barcodeTries_ >= kBarcodeTries) {
    act_ = Act::None;
    noteBarcodeView("gave up");
    err.format("readbarcode %s: no barcode read in %d tries", d.name.c_str(), barcodeTries_);
    return ActionStatus::Failed;
  }
  // turn the tube about its axis to the next of 0, +30, -30, +60, ... +180 deg and read again;
  // an orientation the arm cannot reach is skipped
  Result<> st = Error{ErrorCode::Refused, "no orientation reachable"};
  for (int k = 0; k < 12 && !st.ok(); ++k) {
    const int i = (barcodeTries_ + k) % 12;
    const double offset = (i % 2 ? 1 : -1) * 30 * kDeg * ((i + 1) / 2);
    st = ctrl_->startMove(barcodeStart_ * planar(0, 0, offset));
    if (!st.ok()) ++barcodeTries_;
  }
  if (!st.ok()) {
    act_ = Act::None;
    err.format("readbarcode %s: cannot turn the tube: %s", d.name.c_str(), st.error().message.c_str());
    return ActionStatus::Failed;
  }
  startArm("move", st, err);
  act_ = Act::Barcode;
  barcodePhase_ = 1;
  return ActionStatus::Running;
}

ActionStatus SimRobot::poll(ErrorText& err) {
  const double until = now_ + opt_.chunk;
  switch (act_) {
    case Act::None: return ActionStatus::Succeeded;
    case Act::Planning: return pollPlanning(until, err);
    case Act::Look: return finishLook(err);
    case Act::Arm: return stepArm(until, err);
    case Act::Platform: return stepPlatform(until, err);
    case Act::Barcode: return stepBarcode(until, err);
    case Act::Wait:  // one chunk per poll: a paced loop paces the wait like any motion
      if (actEnd_ - now_ > opt_.chunk) {
        now_ += opt_.chunk;
        return ActionStatus::Running;
      }
      now_ = actEnd_;
      act_ = Act::None;
      return ActionStatus::Succeeded;
  }
  return ActionStatus::Failed;
}

void SimRobot::halt() {
  // A controlled stop of whatever runs, stepped to rest on simulated time; then brakes on. A plan
  // or a look in flight is dropped: nothing moved for it.
  if (act_ == Act::Planning) ctrl_->cancelPlan();
  if (act_ == Act::Look) looks_->cancel();
  if (act_ == Act::Arm || (act_ == Act::Barcode && barcodePhase_ == 1)) {
    ctrl_->halt();
    for (int i = 0; i < 5000 && ctrl_->busy(); ++i) {
      ctrl_->step();
      now_ += opt_.armDt;
    }
  }
  if (act_ == Act::Platform) {
    plat_->platform.halt();
    for (int i = 0; i < 500 && plat_->step(opt_.platformDt) == ActionStatus::Running; ++i) now_ += opt_.platformDt;
    truth_ = pose3(plat_->sim.truth());
    reported_ = pose3(plat_->platform.pose());
  }
  act_ = Act::None;
  if (!ctrl_->busy()) (void)ctrl_->armStop();
}

// Notices for the operator, as they happened (an obstacle on the path, ...).
bool SimRobot::nextNotice(builtins::Notice& out) {
  if (notices_.empty()) return false;
  out.set(notices_.front());
  notices_.pop_front();
  return true;
}

// What the sensors say: the gripper's width tells a nunc tube from a CEDEX cup, the charger's
// contacts tell docking, the arm's joint encoders and brakes tell the park position.
builtins::Sensed SimRobot::sense() const {
  builtins::Sensed s;
  // The fingers stopped on something: its width tells a CEDEX cup (12 mm) from a nunc tube (17 mm).
  const arm::GripperReading g = gripper().read();
  s.gripperHolds = !g.grasped ? std::string() : std::string(g.width < kCupOrTubeWidth ? "cedex" : "nunc");
  bool docked = false;
  for (const auto& d : devs_)
    if (d.kind == "charger" && d.docked) docked = true;
  s.dockedAtCharger = docked;
  s.armParked = parked() && brakesOn();
  return s;
}

std::string SimRobot::deviceSummary() const {
  std::ostringstream o;
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    const Dev& d = devs_[i];
    o << "  " << d.name << " (" << (d.kind.empty() ? "device" : d.kind) << "):";
    if (d.kind == "charger") o << (d.docked ? " platform docked" : " free");
    if (d.kind == "centrifuge")
      o << " lid " << (d.lidOpen ? "open" : "closed") << ", " << (d.running ? "running" : "stopped");
    if (d.kind == "fridge") o << " lid " << (d.lidOpen ? "open" : "closed");
    if (d.kind == "pipette") o << " holds " << (d.pipette.empty() ? "nothing" : d.pipette);
    int full = 0;
    for (const auto& p : d.places) full += p.tube >= 0;
    if (!d.places.empty()) o << " " << full << "/" << d.places.size() << " places full";
    for (const auto& p : d.places)
      if (p.tube >= 0 && d.kind != "rack") o << " [" << p.name << ": " << tubes_[p.tube].id << (tubes_[p.tube].content.empty() ? "" : " " + tubes_[p.tube].content) << "]";
    o << "\n";
  }
  o << "  gripper: " << (heldTube_ >= 0 ? "holds tube " + tubes_[heldTube_].id : std::string("empty")) << ", arm "
    << (parked() ? "parked" : "unfolded") << (simArm_->brakesEngaged() ? ", brakes on" : ", brakes off") << "\n";
  int disposed = 0, dropped = 0;
  for (const auto& t : tubes_) {
    disposed += t.disposed;
    dropped += t.dropped;
  }
  o << "  waste: " << disposed << " tubes disposed" << (dropped ? fmt(", %d tubes DROPPED", dropped) : std::string()) << "\n";
  return o.str();
}

void SimRobot::settle() {
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    Dev& d = devs_[i];
    if (d.kind == "centrifuge" && d.running && now_ - d.runStart >= d.runtime) {
      d.running = false;
      d.runStop = d.runStart + d.runtime;
      const int t = d.places.empty() ? -1 : d.places[0].tube;
      if (t >= 0) {
        tubes_[t].spun += d.runtime;
        if (tubes_[t].content == "sample") {
          sample_.spunSeconds = tubes_[t].spun;
          tubes_[t].content = "spun";
          labDevices_.reportAtPlace(static_cast<int>(i), 0, "spun");
        }
      }
      note(fmt("centrifuge run of %.0f s ended", d.runtime));
    }
  }
  for (Dev& d : devs_) {
    if (d.kind != "cedex" || d.measured < 0) continue;
    Tube& t = tubes_[d.measured];
    if (now_ - d.runStart < d.runtime || t.content != "sample" || sample_.counted) continue;
    std::normal_distribution<double> n(0.0, 1.0);
    std::mt19937_64 r(opt_.seed * 77 + 5);
    sample_.counted = true;
    sample_.cedexTube = t.id;
    sample_.cellCount = 2.4e6 * (1 + 0.1 * n(r));
    sample_.viability = std::min(99.5, 93.0 + 2.0 * n(r));
  }
  readDeviceReports();
}

}  // namespace labseq::lab
