#include "devices/lab/sim_lab.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>

#include "devices/arm/kinematics.hpp"
#include "devices/common/format_text.hpp"
#include "devices/arm/pa10_model.hpp"
#include "devices/arm/sim_backend.hpp"
#include "devices/common/copy_text.hpp"
#include "devices/lab/quantity.hpp"
#include "devices/platform/can_protocol.hpp"
#include "devices/platform/map.hpp"
#include "devices/platform/sim.hpp"
#include "devices/platform/virtual_can.hpp"
#include "devices/robot/places.hpp"
#include "devices/robot/planar.hpp"
#include "devices/vision/lab_data.hpp"
#include "devices/vision/sim_camera.hpp"

namespace labseq::lab {

namespace {

using robot::planar;
using robot::pose3;
using robot::wrap;
using robot::yaw;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kExposure = 0.08;          // s: the camera takes one frame
constexpr double kFingerClearance = 0.004;  // m: open fingers around a standing tube
constexpr double kGraspTolerance = 0.002;   // m: closing this far off the tube axis still centres it
constexpr double kRotorRunDown = 15.0;      // s after the stop button
constexpr double kCamHeight = 0.14;         // m: the camera's viewing height at a taught pose
constexpr double kDockDistance = 0.02;      // m and ...
constexpr double kDockAngle = 2 * kDeg;     // ... rad from the charger's station: its contacts close

Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}
double lateral(const Eigen::Isometry3d& e) { return std::hypot(e.translation().x(), e.translation().y()); }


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

struct SimLab::Tube {
  std::string id;
  bool cedex = false;
  bool barcode = false;
  double labelAngle = 0;   // rad, where the label faces relative to the gripper's x axis
  std::string content;     // "", "sample", "supernatant", "used"
  double spun = 0;         // s in the running centrifuge
  int dev = -1, place = -1;  // where it stands (-1: held, dropped or disposed)
  bool disposed = false, dropped = false;
};

struct SimLab::Place {
  std::string name;
  Eigen::Isometry3d grip = Eigen::Isometry3d::Identity();  // tool pose gripping a tube standing there (device frame)
  int tube = -1;  // the tube really standing there
};

struct SimLab::Dev {
  std::string name, kind, model, slots;
  bool hasStation = false;
  platform::Pose2 station;
  bool hasBase = false;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d hand = Eigen::Isometry3d::Identity();  // moved by hand (device frame)
  std::map<std::string, Eigen::Isometry3d> frames;
  double clearance = 0.002, runtime = 0, window = 0.02;
  std::vector<Place> places;
  bool declaredEmpty = false;  // the inventory says it holds no tubes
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

SimLab::SimLab(LabOptions options) : opt_(std::move(options)), rng_(opt_.seed * 7919 + 1), faultRng_(opt_.faultSeed * 104729 + 17) {}
SimLab::~SimLab() = default;

void SimLab::note(std::string text) { events_.push_back(formatText("[%8.2f s] ", now_) + text); }

robot::Backends SimLab::backends() {
  const robot::Backends twins{*simArm_, simArm_->forceTorque(), simArm_->gripper(), *controllerPort_, plat_->scanner(0), plat_->scanner(1),
          *toolCamera_, *scanner_, labDevices_, *this, this};
  return drivers_ ? drivers_->over(twins) : twins;
}

// ------------------------------------------------------------------------------------------ building

bool SimLab::bringUp(const vm::Program& program, std::string& why) {
  drivers_.reset();  // a second bring-up lets the first one's devices go, whatever fails after
  auto m = platform::Map::load(opt_.mapFile);
  if (!m) {
    why = m.error().message;
    return false;
  }
  map_ = std::make_unique<platform::Map>(std::move(*m));
  auto lab = vision::loadLabData(opt_.modelDir + "/labels.txt");
  if (!lab) {
    why = lab.error().message;
    return false;
  }
  labData_ = std::make_unique<vision::LabData>(std::move(*lab));
  now_ = 0;
  if (!buildDevices(program, why) || !stockTubes(why) || !applyFaults(why)) return false;
  cameras_.clear();
  cameras_.resize(devs_.size());
  std::vector<vision::SimCamera*> renderers;
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    if (const vision::DeviceLayout* layout = labData_->device(devs_[i].model))
      cameras_[i] = std::make_unique<vision::SimCamera>(*labData_, *layout, vision::CameraModel{}, opt_.seed * 31 + i);
    renderers.push_back(cameras_[i].get());
  }
  toolCamera_ = std::make_unique<SimToolCamera>(std::move(renderers), [this] { return cameraScene(); });
  // the barcode scanner sees the held tube in the window of the scanner nearest the tool
  scanner_ = std::make_unique<SimBarcodeScanner>(now_, [this] { return scannerView(); });
  if (opt_.fault == FaultKind::BarcodeUnreadable) scanner_->failNextReads(faultCountdown_);
  buildArm();
  buildPlatform();
  holdAtStart();
  if (robot::anyDriver(opt_.backends)) {
    auto d = robot::Drivers::start(opt_.backends);
    if (!d) {
      why = (opt_.robotFile.empty() ? std::string() : "robot file " + opt_.robotFile + ": ") + d.error().message;
      return false;
    }
    drivers_ = std::move(*d);
  }
  return true;
}

bool SimLab::buildDevices(const vm::Program& program, std::string& why) {
  devs_.assign(program.devices.size(), Dev{});
  for (std::size_t i = 0; i < program.devices.size(); ++i) {
    const vm::Device& d = program.devices[i];
    Dev& dv = devs_[i];
    dv.name = d.name;
    dv.model = robot::deviceModel(d);
    dv.base = d.frame;
    dv.hasBase = !d.frame.isApprox(Eigen::Isometry3d::Identity());
    for (const auto& f : d.frames) dv.frames[f.name] = f.pose;
    for (const auto& [key, value] : d.properties) {
      std::string err;
      if (key == "kind") dv.kind = value;
      else if (key == "slots") dv.slots = value;
      else if (key == "clearance" && !parseQuantity(value, units::Dimension::Length, dv.clearance, err)) { why = "device " + d.name + ": clearance: " + err; return false; }
      else if (key == "runtime" && !parseQuantity(value, units::Dimension::Time, dv.runtime, err)) { why = "device " + d.name + ": runtime: " + err; return false; }
      else if (key == "window" && !parseQuantity(value, units::Dimension::Length, dv.window, err)) { why = "device " + d.name + ": window: " + err; return false; }
    }
    if (d.hasStation) {
      dv.hasStation = true;
      dv.station = {d.station[0], d.station[1], d.station[2]};
      if (!map_->station(d.name))
        if (auto st = map_->addStation(d.name, dv.station, "device " + d.name); !st) {
          why = st.error().message;
          return false;
        }
    }
    std::vector<robot::PlaceSpec> places;
    if (!robot::devicePlaces(d, *labData_, opt_.modelDir, places, why)) return false;
    for (auto& p : places) dv.places.push_back({std::move(p.name), p.grip, -1});
  }
  return true;
}

// The tubes in their places: from the inventory, or the built-in lab of docs/lab.md.
bool SimLab::stockTubes(std::string& why) {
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
        const bool cedex = dv.slots.find("cedex") != std::string::npos, barcode = dv.slots.find("barcode") != std::string::npos;
        for (std::size_t s = 0; s < dv.places.size(); ++s) stock(dev, static_cast<int>(s), newTube(cedex, barcode, ""));
      } else if (dv.kind == "fridge" && !dv.places.empty()) {
        stock(dev, 0, newTube(false, true, "supernatant"));
      } else if (dv.kind == "cedex") {
        stock(dev, 0, newTube(true, false, "used"));
      }
    }
  }
  heldTube_ = -1;  // the tube in the gripper at the start: the robot's inventory holds it there too
  if (opt_.held) {
    const int held = newTube(opt_.held->cedex, opt_.held->labelled, opt_.held->contents);
    if (!opt_.held->barcode.empty()) tubes_[held].id = opt_.held->barcode;
    for (std::size_t t = 0; t + 1 < tubes_.size(); ++t)
      if (tubes_[t].barcode && tubes_[held].barcode && tubes_[t].id == tubes_[held].id) {
        why = "inventory " + inventoryOrigin() + ": barcode \"" + tubes_[held].id + "\" is on the tube in the gripper and on the one in " +
              devs_[tubes_[t].dev].name + " " + devs_[tubes_[t].dev].places[tubes_[t].place].name + " (a barcode names one tube)";
        return false;
      }
    heldTube_ = held;
  }
  return true;
}

// Faults that change the lab before the run, and the countdowns of those that strike later.
bool SimLab::applyFaults(std::string& why) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<HandDisplacement> moved = opt_.moved;
  if (opt_.fault == FaultKind::DeviceMoved) {
    std::vector<int> candidates;
    for (std::size_t i = 0; i < devs_.size(); ++i)
      if (labData_->device(devs_[i].model) && devs_[i].hasBase) candidates.push_back(static_cast<int>(i));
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
    note(formatText("device %s moved by hand: %.1f mm, %.1f mm, %.2f deg", h.device.c_str(), h.dx * 1e3, h.dy * 1e3, h.dtheta / kDeg) +
         (h.raised != 0 || h.tiltX != 0 || h.tiltY != 0
              ? formatText(", raised %.1f mm, tilted %.2f deg about x and %.2f deg about y", h.raised * 1e3, h.tiltX / kDeg, h.tiltY / kDeg)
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
    note(formatText("fault armed: %s (seed %llu, n = %d)", faultName(opt_.fault), static_cast<unsigned long long>(opt_.faultSeed), faultCountdown_));
  return true;
}

void SimLab::buildArm() {
  model_ = std::make_unique<arm::ArmModel>(arm::pa10Model());
  world_ = std::make_unique<arm::SimWorld>();
  arm::SimConfig sc;
  sc.seed = opt_.seed;
  simArm_ = std::make_unique<arm::SimArm>(*model_, *world_, model_->park, sc);
  simArm_->setBrakes(true);
  simArm_->setGuard([this](const Eigen::Isometry3d& tcp, char* reason, std::size_t size) { return guardArm(tcp, reason, size); });
}

// The platform stands at the charger (docked), else at (1 m, 1 m), where the robot believes it starts.
void SimLab::buildPlatform() {
  bus_ = std::make_unique<platform::VirtualCanBus>();
  platform::SimConfig ps;
  ps.seed = static_cast<uint32_t>(opt_.seed);
  platform::CanBus& drivePort = bus_->openPort();
  controllerPort_ = &bus_->openPort();
  plat_ = std::make_unique<platform::SimPlatform>(*map_, drivePort, ps);
  platform::Pose2 start{1.0, 1.0, 0.0};
  station_ = -1;
  for (std::size_t i = 0; i < devs_.size(); ++i)
    if (devs_[i].kind == "charger" && devs_[i].hasStation) {
      start = devs_[i].station;
      station_ = static_cast<int>(i);
    }
  plat_->setPose(start);
  updateDocking();
}

// A restart with a tube in the gripper: the parked arm's fingers closed on it, as a grasp leaves them.
void SimLab::holdAtStart() {
  if (heldTube_ < 0) return;
  const Eigen::Vector3d at = tcp().translation();
  world_->addObject(at, geometry(tubes_[heldTube_].cedex).diameter, 0.01);
  simArm_->gripper().command(true);
  for (int i = 0; i < 100000 && (i == 0 || simArm_->gripper().read().moving); ++i) simArm_->gripper().advance(opt_.armDt, at);
  note("tube " + tubes_[heldTube_].id + " is in the gripper at the start (" + inventoryOrigin() + ")");
}

void SimLab::stock(robot::SampleTracker& tracker) const {
  for (const Tube& t : tubes_) tracker.addTube({t.id, t.cedex, t.barcode, t.content});
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    if (devs_[i].declaredEmpty) tracker.declareEmpty(static_cast<int>(i));
    for (std::size_t p = 0; p < devs_[i].places.size(); ++p)
      if (devs_[i].places[p].tube >= 0) tracker.stock(static_cast<int>(i), static_cast<int>(p), devs_[i].places[p].tube);
  }
  if (heldTube_ >= 0) tracker.stockGripper(heldTube_);
  tracker.setOrigin(inventoryOrigin());
}

std::string SimLab::inventoryOrigin() const { return opt_.inventory ? opt_.inventory->origin : std::string("the built-in inventory"); }

// ------------------------------------------------------------------------------------------ truth

Eigen::Isometry3d SimLab::tcp() const {
  arm::Joints q;
  simArm_->readJoints(q);
  return arm::forward(*model_, q);
}

bool SimLab::atStation(int dev) const {
  if (dev < 0 || station_ < 0) return false;
  const Dev &x = devs_[dev], &y = devs_[station_];
  if (!x.hasStation || !y.hasStation) return false;
  return std::hypot(x.station.x - y.station.x, x.station.y - y.station.y) < 1e-3 && std::abs(wrap(x.station.phi - y.station.phi)) < 1e-3;
}

Eigen::Isometry3d SimLab::trueFrame(int dev) const {
  const Dev& d = devs_[dev];
  if (!d.hasStation) return d.base * d.hand;
  return pose3(plat_->truth()).inverse() * pose3(d.station) * d.base * d.hand;
}

Eigen::Isometry3d SimLab::placePose(int dev, int place) const { return trueFrame(dev) * devs_[dev].places[place].grip; }
std::string SimLab::where(int dev) const { return dev >= 0 ? devs_[dev].name : std::string("no device"); }

bool SimLab::parked() const {
  arm::Joints q;
  simArm_->readJoints(q);
  return (q - model_->park).cwiseAbs().maxCoeff() < 0.05;
}
bool SimLab::brakesOn() const { return simArm_->brakesEngaged(); }
bool SimLab::platformMoving() const { return std::abs(plat_->wheelSpeedLeft()) > 1e-3 || std::abs(plat_->wheelSpeedRight()) > 1e-3; }

Eigen::Vector3d SimLab::lastTrueDeviation() const {
  if (station_ < 0) return Eigen::Vector3d::Zero();
  const platform::Pose2& t = devs_[station_].station;
  const platform::Pose2& p = plat_->truth();
  const double c = std::cos(t.phi), s = std::sin(t.phi);
  return {c * (p.x - t.x) + s * (p.y - t.y), -s * (p.x - t.x) + c * (p.y - t.y), wrap(p.phi - t.phi)};
}

// ------------------------------------------------------------------------------------------ the clock

void SimLab::elapse(robot::Loop loop, double dt) {
  now_ += dt;
  if (loop != robot::Loop::Platform) return;
  plat_->step(dt);
  if (obstacleId_ >= 0 && now_ >= obstacleUntil_) {
    plat_->removeObstacle(obstacleId_);
    obstacleId_ = -1;
    note("the person on the path stepped away");
  }
  if (driving_ && faultArmed_ && opt_.fault == FaultKind::CanTimeout && now_ - driveStart_ > 2.0) {
    faultArmed_ = false;
    canMuted_ = true;
    bus_->mute(platform::can::kOdometry, true);
    note("fault: odometry CAN frames (id 0x181) stop arriving");
  }
  if (opt_.record && !trails_.empty() && ++trailSteps_ % 10 == 0) trails_.back().emplace_back(plat_->truth().x, plat_->truth().y);
  updateDocking();
}

// The charger's contacts close when the platform truly stands at its station.
void SimLab::updateDocking() {
  for (Dev& d : devs_) {
    if (d.kind != "charger" || !d.hasStation) continue;
    const platform::Pose2& p = plat_->truth();
    const bool at = std::hypot(p.x - d.station.x, p.y - d.station.y) < kDockDistance && std::abs(wrap(p.phi - d.station.phi)) < kDockAngle;
    if (at != d.docked && now_ > 0) note(at ? "docked at " + d.name : "undocked from " + d.name);
    d.docked = at;
  }
  bool docked = false;
  for (const Dev& d : devs_) docked = docked || d.docked;
  labDevices_.setCharging(docked);
}

// ------------------------------------------------------------------------------------------ drives

void SimLab::driveBegins(int target, const platform::Path& path) {
  ++drives_;
  station_ = -1;
  driveTarget_ = target;
  driveStart_ = now_;
  trails_.emplace_back();
  trailSteps_ = 0;
  driving_ = true;
  // the drive faults strike on the n-th drive to a device (`mobile move`)
  if (target >= 0 && (opt_.fault == FaultKind::Obstacle || opt_.fault == FaultKind::CanTimeout) && faultCountdown_ > 0 && --faultCountdown_ == 0)
    faultArmed_ = true;
  if (faultArmed_ && opt_.fault == FaultKind::Obstacle) {
    faultArmed_ = false;
    const auto& pts = path.points;
    if (pts.size() >= 2) {
      const Eigen::Vector2d a = pts[0], b = pts[1];
      const double len = (b - a).norm();
      const Eigen::Vector2d at = a + (b - a) * std::min(1.0, 1.2 / std::max(len, 1e-6));
      obstacleId_ = plat_->addObstacle(at, 0.2);
      const double hold = 5 + static_cast<double>(faultRng_() % 36);  // 5..40 s
      obstacleUntil_ = now_ + hold;
      note(formatText("fault: a person stands on the path to %s at %.2f m %.2f m for %.0f s", where(target).c_str(), at.x(), at.y(), hold));
    }
  }
}

void SimLab::driveEnded(bool ok) {
  driving_ = false;
  if (canMuted_) {
    bus_->mute(platform::can::kOdometry, false);
    canMuted_ = false;
  }
  if (obstacleId_ >= 0) {
    plat_->removeObstacle(obstacleId_);
    obstacleId_ = -1;
  }
  station_ = ok ? driveTarget_ : -1;
}

// ------------------------------------------------------------------------------------------ arm motions

void SimLab::armMotionBegins(const robot::ArmMotionStart& motion) {
  armMoving_ = true;
  motionKind_ = motion.kind;
  motionStart_ = now_;
  maxForce_ = 0;
  guardPeriods_ = 0;
  pendingStop_.clear();
  lidMotion_ = 0;
  pressing_ = false;
  pressDev_ = -1;
  world_->planes.clear();
  if (motion.kind == "move" || motion.kind == "circle") hookLids(motion);
  if (motion.kind == "fmove") placeContacts(motion);
  if (motion.kind == "open" || motion.kind == "close") {
    world_->objects.clear();
    if (motion.kind == "close" && heldTube_ < 0) closeFingers();
  }
  // the tube-dropped fault strikes in the n-th motion with a tube in the gripper
  if (opt_.fault == FaultKind::TubeDropped && heldTube_ >= 0 && faultCountdown_ > 0 && --faultCountdown_ == 0) faultArmed_ = true;
}

// A hooked lid goes along: the fridge's slides with a move from its handle along the handle's y,
// the centrifuge's swings open with an arc from its handle (and shut with one that ends there).
void SimLab::hookLids(const robot::ArmMotionStart& motion) {
  const Eigen::Isometry3d at = tcp();
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    Dev& d = devs_[i];
    const int dev = static_cast<int>(i);
    if (!d.hasFrame("lid") || !atStation(dev)) continue;
    if (d.kind == "fridge" && motion.kind == "move") {
      const Eigen::Isometry3d handle = trueFrame(dev) * d.frames["lid"] * translation(0, -d.slide, 0);
      if ((handle.inverse() * at).translation().norm() > 0.004) continue;  // not at the handle
      const Eigen::Isometry3d t = handle.inverse() * motion.target;
      if (std::abs(t.translation().z()) < 0.004 && std::abs(t.translation().x()) < 0.004 && std::abs(t.translation().y()) > 0.01) {
        lidDev_ = dev;
        lidMotion_ = t.translation().y() < 0 ? 2 : -2;  // along -y opens
      }
    }
    if (d.kind == "centrifuge" && motion.kind == "circle") {
      const Eigen::Isometry3d handle = trueFrame(dev) * d.frames["lid"];
      const double hooked = (handle.inverse() * at).translation().norm();
      const double endsAt = (handle.inverse() * motion.target).translation().norm();
      if (!d.lidOpen && hooked < 0.004) {
        settle();
        if (d.running || now_ < d.runStop + kRotorRunDown)  // the lock holds the hook: the arm stops at once
          pendingStop_ = formatText("the centrifuge lid is locked while the rotor turns (%s, %.0f s since the stop button)",
                             d.running ? "running" : "running down", now_ - d.runStop);
        lidDev_ = dev;
        lidMotion_ = 1;
      } else if (d.lidOpen && endsAt < 0.004) {
        lidDev_ = dev;
        lidMotion_ = -1;
      }
    }
  }
}

// What a force-guarded move meets: a seat under the held tube, a button, or nothing.
void SimLab::placeContacts(const robot::ArmMotionStart& motion) {
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    const int dev = static_cast<int>(i);
    if (!atStation(dev)) continue;
    Dev& d = devs_[i];
    if (heldTube_ >= 0)
      for (std::size_t p = 0; p < d.places.size(); ++p) {
        const Eigen::Isometry3d g = placePose(dev, static_cast<int>(p));
        if (lateral(g.inverse() * motion.target) < 0.004) world_->addPlane(g.translation(), -g.linear().col(2));
      }
    if (d.hasFrame("button")) {
      const Eigen::Isometry3d b = trueFrame(dev) * d.frames["button"];
      if (lateral(b.inverse() * motion.target) < 0.008) {
        world_->addPlane(b.translation(), -b.linear().col(2));
        pressing_ = true;
        pressDev_ = dev;
      }
    }
  }
  if (opt_.fault == FaultKind::ForceLimit && motion.guarded && faultCountdown_ > 0 && --faultCountdown_ == 0) {
    // something in the way, 10 mm before the target
    const Eigen::Isometry3d early = motion.target * translation(0, 0, -0.010);
    world_->addPlane(early.translation(), -motion.target.linear().col(2));
    note("fault: an obstacle lies 10 mm before the target of the force-guarded move at " + where(station_));
  }
}

// Closing fingers: a tube between them (on its axis, at its grip height) is grasped; one they
// meet off its axis is a collision.
void SimLab::closeFingers() {
  const Eigen::Isometry3d at = tcp();
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    if (!atStation(static_cast<int>(i))) continue;
    for (std::size_t p = 0; p < devs_[i].places.size(); ++p) {
      const int t = devs_[i].places[p].tube;
      if (t < 0) continue;
      const Eigen::Isometry3d e = placePose(static_cast<int>(i), static_cast<int>(p)).inverse() * at;
      const double lat = lateral(e), dz = std::abs(e.translation().z());
      if (lat <= kGraspTolerance && dz <= 0.004) {
        world_->addObject(at.translation(), geometry(tubes_[t].cedex).diameter, 0.01);
      } else if (lat < 0.006 && dz < 0.02) {
        pendingStop_ = formatText("collision: the fingers closed %.1f mm off the axis and %.1f mm off the grip height of tube %s in %s %s "
                           "(they need <= %.1f mm)",
                           lat * 1e3, dz * 1e3, tubes_[t].id.c_str(), devs_[i].name.c_str(), devs_[i].places[p].name.c_str(), kGraspTolerance * 1e3);
      }
    }
  }
}

// The lab's physics behind the arm backend, at the end of every control period of a motion: a
// collision found when it started, the largest true force (a button pressed), and every 5
// periods the checks of checkMotion, whose failure is a collision the arm's protective stop answers.
bool SimLab::guardArm(const Eigen::Isometry3d& at, char* why, std::size_t size) {
  if (!armMoving_) return true;
  if (!pendingStop_.empty()) {
    copyText(pendingStop_, why, size);
    pendingStop_.clear();
    return false;
  }
  maxForce_ = std::max(maxForce_, simArm_->trueWrench().head<3>().norm());
  if (++guardPeriods_ % 5 != 0) return true;
  std::string collision;  // composed only when there is one
  if (checkMotion(at, collision)) return true;
  copyText(collision, why, size);
  return false;
}

// Physical checks along an arm motion: a held tube entering a place, the needle entering a tube.
bool SimLab::checkMotion(const Eigen::Isometry3d& at, std::string& why) {
  if (faultArmed_ && heldTube_ >= 0 && now_ - motionStart_ > 0.3) {
    // the tube slips out: the fingers close on nothing, which the robot's gripper reading tells it
    faultArmed_ = false;
    Tube& t = tubes_[heldTube_];
    t.dropped = true;
    heldTube_ = -1;
    world_->objects.clear();
    simArm_->gripper().slip();
    note(formatText("fault: tube %s slipped out of the gripper at %s", t.id.c_str(), where(station_).c_str()));
    return true;
  }
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    if (!atStation(static_cast<int>(i))) continue;
    Dev& d = devs_[i];
    for (std::size_t p = 0; p < d.places.size(); ++p) {
      const Eigen::Isometry3d e = placePose(static_cast<int>(i), static_cast<int>(p)).inverse() * at;
      const double lat = lateral(e), z = e.translation().z();
      if (heldTube_ >= 0) {
        const double depth = std::min(0.03, geometry(tubes_[heldTube_].cedex).below);
        if (z > -depth && lat < 0.006) {  // the tube's lower end is in the place's opening
          if (d.places[p].tube >= 0) {
            why = formatText("collision: tube %s hit tube %s standing in %s %s", tubes_[heldTube_].id.c_str(), tubes_[d.places[p].tube].id.c_str(),
                      d.name.c_str(), d.places[p].name.c_str());
            return false;
          }
          if ((d.kind == "centrifuge" || d.kind == "fridge") && !d.lidOpen) {
            why = formatText("collision: tube %s hit the closed lid of %s", tubes_[heldTube_].id.c_str(), d.name.c_str());
            return false;
          }
          if (lat > d.clearance) {
            why = formatText("collision: tube %s entered %s %s %.2f mm off its axis (the device allows %.2f mm)", tubes_[heldTube_].id.c_str(),
                      d.name.c_str(), d.places[p].name.c_str(), lat * 1e3, d.clearance * 1e3);
            return false;
          }
          if (z > 0.004) {
            why = formatText("collision: tube %s pushed %.1f mm into the bottom of %s %s", tubes_[heldTube_].id.c_str(), z * 1e3, d.name.c_str(),
                      d.places[p].name.c_str());
            return false;
          }
        }
      } else if (d.places[p].tube >= 0 && simArm_->gripper().read().width > 0.03) {
        if (z > -0.015 && lat < 0.006 && lat > kFingerClearance) {
          why = formatText("collision: the open fingers hit tube %s in %s %s (%.1f mm off its axis, they allow %.1f mm)",
                    tubes_[d.places[p].tube].id.c_str(), d.name.c_str(), d.places[p].name.c_str(), lat * 1e3, kFingerClearance * 1e3);
          return false;
        }
      }
    }
    if (d.kind == "pipette" && d.hasFrame("needle") && heldTube_ >= 0) {
      const Eigen::Vector3d tip = at.inverse() * (trueFrame(static_cast<int>(i)) * d.frames["needle"]).translation();
      const TubeGeometry g = geometry(tubes_[heldTube_].cedex);
      const double lat = std::hypot(tip.x(), tip.y());
      // the tip within the tube's cross-section and height, off its axis: it meets the rim or the wall
      if (tip.z() > -g.top && tip.z() < g.below && lat < g.diameter / 2 + 0.001 && lat > std::min(d.clearance, g.diameter / 2 - 0.001)) {
        why = formatText("collision: the pipette needle hit the rim of tube %s (%.2f mm off its axis, allowed %.2f mm)", tubes_[heldTube_].id.c_str(),
                  lat * 1e3, std::min(d.clearance, g.diameter / 2 - 0.001) * 1e3);
        return false;
      }
    }
  }
  if (lidMotion_ == 1 && opt_.fault == FaultKind::LidStuck && faultCountdown_ > 0 && now_ - motionStart_ > 0.2) {
    faultCountdown_ = 0;
    why = formatText("the lid of %s does not open: stuck (the hook met more than 40 N after 2 mm)", where(lidDev_).c_str());
    note("fault: " + why);
    return false;
  }
  return true;
}

// Device state changes when an arm motion has ended.
void SimLab::armMotionEnded(bool ok) {
  armMoving_ = false;
  if (ok) {
    gripperEnded();
    lidsAndButtonsEnded();
    samplerAndPipette();
  }
  lidMotion_ = 0;
  pressing_ = false;
  world_->planes.clear();
}

// A grasp takes the tube between the fingers out of its place; a release puts it into the free
// place under it, into the waste bin, or lets it fall.
void SimLab::gripperEnded() {
  const Eigen::Isometry3d at = tcp();
  if (motionKind_ == "close" && heldTube_ < 0 && simArm_->gripper().read().grasped) {
    for (std::size_t i = 0; i < devs_.size() && heldTube_ < 0; ++i) {
      if (!atStation(static_cast<int>(i))) continue;
      for (std::size_t p = 0; p < devs_[i].places.size(); ++p) {
        const int t = devs_[i].places[p].tube;
        if (t < 0 || lateral(placePose(static_cast<int>(i), static_cast<int>(p)).inverse() * at) > kGraspTolerance) continue;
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
  if (motionKind_ != "open" || heldTube_ < 0) return;
  Tube& tube = tubes_[heldTube_];
  bool done = false;
  for (std::size_t i = 0; i < devs_.size() && !done; ++i) {
    if (!atStation(static_cast<int>(i))) continue;
    Dev& d = devs_[i];
    for (std::size_t p = 0; p < d.places.size() && !done; ++p) {
      const Eigen::Isometry3d e = placePose(static_cast<int>(i), static_cast<int>(p)).inverse() * at;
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
      const Eigen::Isometry3d e = (trueFrame(static_cast<int>(i)) * d.frames["drop"]).inverse() * at;
      if (lateral(e) <= d.window / 2 && std::abs(e.translation().z()) < 0.1) {
        tube.disposed = true;
        note("dropped tube " + tube.id + " into " + d.name);
        done = true;
      }
    }
  }
  if (!done) {
    tube.dropped = true;
    note("tube " + tube.id + " was released over no free place at " + where(station_) + ": it fell");
  }
  heldTube_ = -1;
  world_->objects.clear();
}

void SimLab::lidsAndButtonsEnded() {
  const Eigen::Isometry3d at = tcp();
  if (lidMotion_ != 0 && lidDev_ >= 0) {
    Dev& d = devs_[lidDev_];
    if (lidMotion_ == 1) d.lidOpen = true;
    if (lidMotion_ == -1) d.lidOpen = false;
    if (std::abs(lidMotion_) == 2) {
      const Eigen::Isometry3d closed = trueFrame(lidDev_) * d.frames["lid"];
      d.slide = std::max(0.0, -(closed.inverse() * at).translation().y());
      d.lidOpen = d.slide > 0.11;
    }
  }
  if (!pressing_ || pressDev_ < 0 || maxForce_ < 3.0) return;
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
      note(formatText("centrifuge stopped after %.0f s", now_ - d.runStart));
    } else if (d.lidOpen) {
      note("centrifuge: start refused, the lid is open");
    } else {
      d.running = true;
      d.runStart = now_;
      note(formatText("centrifuge started (%.0f s run)", d.runtime));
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

// The sampler fills a tube seated in it; the pipette transfers when a tube leaves the needle.
void SimLab::samplerAndPipette() {
  const Eigen::Isometry3d at = tcp();
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    Dev& d = devs_[i];
    if (!atStation(static_cast<int>(i))) continue;
    if (d.kind == "sampler" && !d.places.empty()) {
      const Eigen::Isometry3d e = placePose(static_cast<int>(i), 0).inverse() * at;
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
          note(formatText("sampler: tube left after %.1f s, not filled (needs %.1f s)", now_ - d.seatedSince, d.runtime));
        }
        d.seatedSince = -1;
      }
    }
    if (d.kind == "pipette" && d.hasFrame("needle")) {
      double depth = -1;
      if (heldTube_ >= 0) {
        const Eigen::Vector3d tip = at.inverse() * (trueFrame(static_cast<int>(i)) * d.frames["needle"]).translation();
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
}

void SimLab::settle() {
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
      note(formatText("centrifuge run of %.0f s ended", d.runtime));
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
}

// ------------------------------------------------------------------------------------------ camera, scanner

// The device the camera looks at (its labels nearest the optical axis), and where they are
// relative to the taught pose (identity when centred).
int SimLab::visibleDevice(Eigen::Isometry3d& residual) const {
  const Eigen::Isometry3d at = tcp();
  int best = -1;
  double bestDist = 0.06;
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    if (!cameras_[i] || !devs_[i].hasBase || !atStation(static_cast<int>(i))) continue;
    const Eigen::Isometry3d e = at.inverse() * trueFrame(static_cast<int>(i)) * translation(0, 0, -kCamHeight);
    const double dist = e.translation().norm();
    if (dist < bestDist && Eigen::AngleAxisd(e.linear()).angle() < 25 * kDeg) {
      bestDist = dist;
      best = static_cast<int>(i);
      residual = e;
    }
  }
  return best;
}

void SimLab::lookBegins(bool model) { lookModel_ = model; }

// What the camera at the tool sees when it exposes (asked by SimToolCamera only): the device in
// view, where it truly is, its rack slots, the model fault. The exposure takes its time.
CameraScene SimLab::cameraScene() {
  now_ += kExposure;
  CameraScene s;
  s.device = visibleDevice(s.residual);
  if (s.device >= 0 && devs_[s.device].kind == "rack" && cameras_[s.device])
    for (std::size_t p = 0; p < devs_[s.device].places.size(); ++p) cameras_[s.device]->setSlotFull(p, devs_[s.device].places[p].tube >= 0);
  if (opt_.fault == FaultKind::ModelNotFound && faultCountdown_ > 0 && lookModel_ && s.device >= 0 && lookStop_ != drives_) {
    // the labels of the device located first at the n-th stop are covered, for that look
    lookStop_ = drives_;
    if (--faultCountdown_ == 0) {
      s.covered = true;
      note("fault: the labels of " + where(s.device) + " are covered");
    }
  }
  return s;
}

// What the window of the scanner nearest the tool shows: the held tube, its label, where it is.
// The physical scanner at the tube reads it, whichever device the script named: the robot has one
// barcode backend, as the real robot has one scanner.
ScannerView SimLab::scannerView() const {
  ScannerView v;
  if (heldTube_ < 0) return v;
  const Eigen::Isometry3d at = tcp();
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    const Dev& d = devs_[i];
    if (d.kind != "scanner" || !d.hasFrame("window") || !atStation(static_cast<int>(i))) continue;
    const Eigen::Isometry3d e = (trueFrame(static_cast<int>(i)) * d.frames.at("window")).inverse() * at;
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

// What the simulated scanner saw at a read that gave no code, as the lab's truth, for the events.
void SimLab::barcodeMissed(bool givingUp) {
  const ScannerView& v = scanner_->lastView();
  if (scanner_->lastSpoiled()) note(formatText("fault: the scanner failed to read tube %s (%d more)", v.code, scanner_->failuresLeft()));
  if (givingUp)
    note(formatText("scanner gave up: tube %s (%s, label %.0f deg from the window, %.1f mm off)", v.code, v.labelled ? "labelled" : "no label",
             v.facing / kDeg, v.lateral * 1e3));
}

// ------------------------------------------------------------------------------------------ summaries

std::string SimLab::deviceSummary() const {
  std::ostringstream o;
  for (const Dev& d : devs_) {
    o << "  " << d.name << " (" << (d.kind.empty() ? "device" : d.kind) << "):";
    if (d.kind == "charger") o << (d.docked ? " platform docked" : " free");
    if (d.kind == "centrifuge") o << " lid " << (d.lidOpen ? "open" : "closed") << ", " << (d.running ? "running" : "stopped");
    if (d.kind == "fridge") o << " lid " << (d.lidOpen ? "open" : "closed");
    if (d.kind == "pipette") o << " holds " << (d.pipette.empty() ? "nothing" : d.pipette);
    int full = 0;
    for (const auto& p : d.places) full += p.tube >= 0;
    if (!d.places.empty()) o << " " << full << "/" << d.places.size() << " places full";
    for (const auto& p : d.places)
      if (p.tube >= 0 && d.kind != "rack")
        o << " [" << p.name << ": " << tubes_[p.tube].id << (tubes_[p.tube].content.empty() ? "" : " " + tubes_[p.tube].content) << "]";
    o << "\n";
  }
  o << "  gripper: " << (heldTube_ >= 0 ? "holds tube " + tubes_[heldTube_].id : std::string("empty")) << ", arm "
    << (parked() ? "parked" : "unfolded") << (brakesOn() ? ", brakes on" : ", brakes off") << "\n";
  int disposed = 0, dropped = 0;
  for (const auto& t : tubes_) {
    disposed += t.disposed;
    dropped += t.dropped;
  }
  o << "  waste: " << disposed << " tubes disposed" << (dropped ? formatText(", %d tubes DROPPED", dropped) : std::string()) << "\n";
  return o.str();
}

std::string SimLab::inventoryReport(const robot::SampleTracker& tracker) const {
  std::ostringstream o;
  int mismatches = 0;
  auto name = [this](int tube, const char* none) { return tube >= 0 ? tubes_[tube].id : std::string(none); };
  for (std::size_t i = 0; i < devs_.size(); ++i) {
    const Dev& d = devs_[i];
    if (d.places.empty()) continue;
    int believed = 0, real = 0;
    for (std::size_t p = 0; p < d.places.size(); ++p) {
      believed += tracker.at(static_cast<int>(i), static_cast<int>(p)) >= 0;
      real += d.places[p].tube >= 0;
    }
    o << "  " << d.name << ": " << believed << "/" << d.places.size() << " places full by the inventory" << (d.declaredEmpty ? " (declared empty)" : "");
    if (real != believed) o << ", " << real << " really";
    o << "\n";
    for (std::size_t p = 0; p < d.places.size(); ++p) {
      const int thought = tracker.at(static_cast<int>(i), static_cast<int>(p));
      if (thought == d.places[p].tube) continue;
      ++mismatches;
      o << "    differs at " << d.places[p].name << ": the inventory says " << name(thought, "free") << ", it holds " << name(d.places[p].tube, "nothing")
        << "\n";
    }
  }
  o << "  gripper: " << name(tracker.held(), "empty") << " by the inventory\n";
  o << "  " << mismatches << (mismatches == 1 ? " place differs" : " places differ") << " from the lab (" << inventoryOrigin() << ")\n";
  return o.str();
}

}  // namespace labseq::lab
