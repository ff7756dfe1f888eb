#include "devices/robot/robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "devices/arm/controller.hpp"
#include "devices/arm/kinematics.hpp"
#include "devices/common/format_text.hpp"
#include "devices/arm/pa10_model.hpp"
#include "devices/platform/map.hpp"
#include "devices/platform/mobile_platform.hpp"
#include "devices/robot/barcode_scanner.hpp"
#include "devices/robot/lab_devices.hpp"
#include "devices/robot/planar.hpp"
#include "devices/vision/engine.hpp"
#include "devices/vision/lab_data.hpp"

namespace labseq::robot {

namespace {


constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kCamHeight = 0.14;         // m: the camera's viewing height at a taught pose
constexpr int kBarcodeTries = 24;           // two turns of the tube
constexpr double kCupOrTubeWidth = 0.0145;  // m between the fingers: below, a CEDEX cup (12 mm); above, a nunc tube (17 mm)

Eigen::Isometry3d planarPart(const Eigen::Isometry3d& t) { return planar(t.translation().x(), t.translation().y(), yaw(t)); }
Eigen::Isometry3d lift(double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation().z() = z;
  return t;
}


ActionStatus failWith(vm::ErrorText& err, const Result<>& st) {
  err.format("%s", st.error().message.c_str());
  return ActionStatus::Failed;
}

}  // namespace

const Eigen::Isometry3d* Robot::Dev::frame(std::string_view n) const {
  for (const auto& f : frames)
    if (f.name == n) return &f.pose;
  return nullptr;
}

Robot::Robot(Hardware& hardware, RobotConfig config) : hardware_(hardware), cfg_(std::move(config)) {}
Robot::~Robot() = default;

double Robot::time() const { return hw_ ? hw_->clock.now() : 0.0; }
void Robot::note(std::string text) { events_.push_back(formatText("[%8.2f s] ", time()) + text); }

void Robot::message(std::string_view text) {
  messages_.push_back(formatText("[%8.2f s] ", time()) + std::string(text));
  operatorMessages_.push_back({time(), std::string(text)});
}

// ------------------------------------------------------------------------------------------ bind

bool Robot::bind(const vm::Program& program, std::string& why) {
  prog_ = &program;
  looks_.reset();  // a look still in flight finishes before its engine and camera go
  ctrl_.reset();   // the engines go before the hardware they run over is brought up anew
  platform_.reset();
  hw_.reset();
  if (!bindDevices(program, why) || !hardware_.bringUp(program, why)) return false;
  hw_ = std::make_unique<Backends>(hardware_.backends());
  if (!bindVision(program, why)) return false;
  tracker_ = SampleTracker{};
  for (const Dev& d : devs_) {
    const int dev = tracker_.addDevice(d.name, d.kind == "waste", false);
    for (const PlaceSpec& p : d.places) tracker_.addPlace(dev, p.name, p.grip);
  }
  hardware_.stock(tracker_);
  inventoryStart_ = tracker_.json();

  model_ = std::make_unique<arm::ArmModel>(arm::pa10Model());
  arm::ControllerConfig cc;
  cc.dt = cfg_.armDt;
  ctrl_ = std::make_unique<arm::ArmController>(hw_->arm, hw_->forceTorque, hw_->gripper, *model_, cc);

  // The platform starts localized at the charger (where the robot rests), else at (1 m, 1 m).
  platform::PlatformConfig pc;
  pc.obstacleTimeout = cfg_.obstacleTimeout;
  platform_ = std::make_unique<platform::MobilePlatform>(*map_, hw_->can, hw_->frontLaser, hw_->backLaser, pc);
  start_ = {1.0, 1.0, 0.0};
  station_ = -1;
  for (std::size_t i = 0; i < devs_.size(); ++i)
    if (devs_[i].kind == "charger" && devs_[i].hasStation) {
      start_ = devs_[i].station;
      station_ = static_cast<int>(i);
    }
  platform_->setPose(start_, cfg_.startSigmaXy, cfg_.startSigmaPhi);
  platform_->onObstacle([this](const platform::ObstacleEvent& e) {
    const bool blocked = e.kind == platform::ObstacleEvent::Blocked;
    std::string text = blocked ? formatText("the platform stopped for an obstacle at %.2f m %.2f m; it waits up to %.0f s for the path to clear", e.pose.x,
                                     e.pose.y, cfg_.obstacleTimeout)
                               : formatText("the obstacle at %.2f m %.2f m is gone: the platform drives on", e.pose.x, e.pose.y);
    note(text);
    notices_.push_back(std::move(text));
  });
  reported_ = pose3(start_);
  act_ = Act::None;
  ctrl_->senseGripper();
  return true;
}

// The devices as the scripts give them: stations (checked against the map), frames (checked
// against the motions' transforms), places.
bool Robot::bindDevices(const vm::Program& program, std::string& why) {
  auto m = platform::Map::load(cfg_.mapFile);
  if (!m) {
    why = m.error().message;
    return false;
  }
  map_ = std::make_unique<platform::Map>(std::move(*m));
  devs_.assign(program.devices.size(), Dev{});
  for (std::size_t i = 0; i < program.devices.size(); ++i) {
    const vm::Device& d = program.devices[i];
    Dev& dv = devs_[i];
    dv.name = d.name;
    dv.kind = std::string(deviceProperty(d, "kind"));
    dv.model = deviceModel(d);
    dv.base = d.frame;
    dv.frames = d.frames;
    if (d.hasStation) {
      dv.hasStation = true;
      dv.station = {d.station[0], d.station[1], d.station[2]};
      if (const platform::Station* s = map_->station(d.name)) {
        const double dp = std::hypot(s->pose.x - dv.station.x, s->pose.y - dv.station.y);
        const double da = std::abs(wrap(s->pose.phi - dv.station.phi));
        if (dp > 1e-3 || da > 0.05 * kDeg) {
          why = formatText("station of device '%s' conflicts: the script says %.3f m %.3f m %.2f deg, %s says %.3f m %.3f m %.2f deg",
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
    for (const auto& f : dv.frames) {
      const std::string tname = d.name + "_" + f.name;
      for (std::size_t g = 0; g < program.globalTrsfNames.size(); ++g)
        if (program.globalTrsfNames[g] == tname) {
          const Eigen::Isometry3d& t = program.globalTrsfInit[g];
          const double dp = (t.translation() - f.pose.translation()).norm();
          const double da = Eigen::AngleAxisd(t.linear().transpose() * f.pose.linear()).angle();
          if (dp > 1e-4 || da > 1e-3) {
            why = formatText("transform '%s' differs from frame '%s' of device '%s' by %.2f mm and %.3f deg", tname.c_str(), f.name.c_str(),
                      d.name.c_str(), dp * 1e3, da / kDeg);
            return false;
          }
        }
    }
  }
  return true;
}

bool Robot::bindVision(const vm::Program& program, std::string& why) {
  auto lab = vision::loadLabData(cfg_.modelDir + "/labels.txt");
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
  vision_ = std::make_unique<vision::VisionEngine>(std::move(*colors));
  if (auto st = vision_->loadModels(cfg_.modelDir); !st) {
    why = st.error().message;
    return false;
  }
  for (const auto& c : program.colors) {
    auto a = labData_->colorAngle(c.name);
    if (!a) {
      why = "color '" + c.name + "' of the scripts is not a color of the vision models (" + cfg_.modelDir + "/labels.txt)";
      return false;
    }
    if (std::abs(wrap(*a - c.angle)) > 0.5 * kDeg) {
      why = formatText("color '%s': the scripts say %.1f deg, the vision models %.1f deg", c.name.c_str(), c.angle / kDeg, *a / kDeg);
      return false;
    }
  }
  for (std::size_t i = 0; i < devs_.size(); ++i)
    if (!devicePlaces(program.devices[i], *labData_, cfg_.modelDir, devs_[i].places, why)) return false;
  looks_ = std::make_unique<Looks>(*vision_, hw_->camera, cfg_.snapshotDir);
  return true;
}

// ------------------------------------------------------------------------------------------ frames

bool Robot::sameStation(int a, int b) const {
  if (a < 0 || b < 0) return false;
  const Dev &x = devs_[a], &y = devs_[b];
  if (!x.hasStation || !y.hasStation) return false;
  return std::hypot(x.station.x - y.station.x, x.station.y - y.station.y) < 1e-3 && std::abs(wrap(x.station.phi - y.station.phi)) < 1e-3;
}

Eigen::Isometry3d Robot::deviceFrame(uint32_t device) {
  if (device >= devs_.size()) return Eigen::Isometry3d::Identity();
  const Dev& d = devs_[device];
  if (!d.hasStation) return d.base;
  return reported_.inverse() * pose3(d.station) * d.base;
}

// Where the robot believes a device is: the camera's measurement since the platform stopped, else
// the device's frame from the reported platform pose.
Eigen::Isometry3d Robot::believedFrame(int dev) const {
  const Dev& d = devs_[dev];
  if (d.seen) return d.seenFrame;
  return d.hasStation ? reported_.inverse() * pose3(d.station) * d.base : d.base;
}

std::string Robot::where(int dev) const { return dev >= 0 ? devs_[dev].name : std::string("no device"); }
Eigen::Isometry3d Robot::toolPose() const { return ctrl_->tcp(); }
bool Robot::parked() const { return (ctrl_->joints() - model_->park).cwiseAbs().maxCoeff() < 0.05; }
bool Robot::brakesOn() const { return hw_->arm.brakesEngaged(); }
bool Robot::docked() const { return hw_->labDevices.charging(); }

const std::vector<Snapshot>& Robot::snapshots() const {
  static const std::vector<Snapshot> none;
  return looks_ ? looks_->snapshots() : none;
}

double Robot::minJointMargin() const {
  double m = 1e9;
  for (const auto& r : armLog_) m = std::min(m, r.jointMargin);
  return m;
}
double Robot::parkJointMargin() const { return arm::jointLimitMargin(*model_, model_->park).margin; }
int Robot::parkJoint() const { return arm::jointLimitMargin(*model_, model_->park).joint + 1; }

// ------------------------------------------------------------------------------------------ inventory

// Sample tracking after a gripper action: a grasp the gripper felt, a release, at the places
// where the robot believes it did them. A tube let go over no place the robot knows fell.
bool Robot::trackInventory(vm::ErrorText& err) {
  const Whereabouts here{[this](int dev) { return sameStation(dev, station_); }, [this](int dev) { return believedFrame(dev); }};
  std::string why;
  const bool gripping = motionKind_ == "close" && tracker_.held() == SampleTracker::kNone && ctrl_->grasped();
  const bool releasing = motionKind_ == "open" && tracker_.held() != SampleTracker::kNone;
  if (gripping && !tracker_.grasped(ctrl_->tcp(), here, why)) note("inventory: " + why + " at " + where(station_));
  if (releasing) {
    const std::string tube = tracker_.tube(tracker_.held()).id;
    if (!tracker_.released(ctrl_->tcp(), here, why)) {
      tracker_.lost();
      note("inventory: " + why + " at " + where(station_));
      err.format("open: tube %s was released over no free place at %s: it fell", tube.c_str(), where(station_).c_str());
      return false;
    }
  }
  return true;
}

// The robot learns what the devices did to its tubes through LabDevices only.
void Robot::readDeviceReports() {
  DeviceReport r;
  while (hw_->labDevices.nextReport(r)) tracker_.apply(r);
}

// ------------------------------------------------------------------------------------------ arm

// The controller plans on its worker thread; poll() starts the motion once the plan is in.
ActionStatus Robot::requestArm(const char* what, const Eigen::Isometry3d& target, bool guarded, const Result<>& requested, vm::ErrorText& err) {
  if (!requested) return failWith(err, requested);
  planKind_ = what;
  planTarget_ = target;
  planGuarded_ = guarded;
  act_ = Act::Planning;
  return ActionStatus::Running;
}

void Robot::awaitWorkers() const {
  if (act_ == Act::Planning && ctrl_->planning()) ctrl_->awaitPlan();
  if (act_ == Act::Look) looks_->wait();
}

ActionStatus Robot::pollPlanning(double until, vm::ErrorText& err) {
  const ActionStatus s = ctrl_->pollPlan();
  if (s == ActionStatus::Running && ctrl_->planning()) return s;
  if (s != ActionStatus::Running) {
    act_ = Act::None;
    err.format("%s", ctrl_->planFailure());
    return ActionStatus::Failed;
  }
  if (hw_->observer) hw_->observer->armMotionBegins({planKind_, planTarget_, planGuarded_, station_});
  startArm(planKind_);
  return stepArm(until, err);
}

void Robot::startArm(const char* what) {
  act_ = Act::Arm;
  motionKind_ = what;
  ArmMotionRecord r;
  r.start = time();
  r.kind = what;
  r.device = where(station_);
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
}

ActionStatus Robot::armStart(vm::ErrorText& err) {
  auto st = ctrl_->armStart();
  return st ? ActionStatus::Succeeded : failWith(err, st);
}

ActionStatus Robot::armStop(vm::ErrorText& err) {
  auto st = ctrl_->armStop();
  return st ? ActionStatus::Succeeded : failWith(err, st);
}

ActionStatus Robot::beginApproach(const Eigen::Isometry3d& target, vm::ErrorText& err) {
  return requestArm("approach", target, false, ctrl_->requestApproach(target), err);
}

ActionStatus Robot::beginRetreat(const Eigen::Isometry3d& from, vm::ErrorText& err) {
  return requestArm("retreat", from, false, ctrl_->requestRetreat(from), err);
}

ActionStatus Robot::beginMove(const Eigen::Isometry3d& target, bool jointSpace, vm::ErrorText& err) {
  auto st = jointSpace ? ctrl_->requestMovej(target) : ctrl_->requestMove(target);
  return requestArm(jointSpace ? "movej" : "move", target, false, st, err);
}

ActionStatus Robot::beginCircle(const Eigen::Isometry3d& start, const Eigen::Isometry3d& via, const Eigen::Isometry3d& end, vm::ErrorText& err) {
  const double off = (ctrl_->tcp().translation() - start.translation()).norm();
  if (off > 0.002) {
    err.format("circle: the arm is %.1f mm from the arc's start (move there first)", off * 1e3);
    return ActionStatus::Failed;
  }
  return requestArm("circle", end, false, ctrl_->requestCircle(via, end), err);
}

ActionStatus Robot::beginForceMove(const Eigen::Isometry3d& target, const ForceSpec* ctrl, const ForceSpec* abort, vm::ErrorText& err) {
  return requestArm("fmove", target, ctrl == nullptr, ctrl_->requestFmove(ForceSpec::combine(ctrl, abort), target), err);
}

ActionStatus Robot::beginGripper(bool close, vm::ErrorText& err) {
  const char* what = close ? "close" : "open";
  auto st = ctrl_->startGripper(close);
  if (!st) return failWith(err, st);
  if (hw_->observer) hw_->observer->armMotionBegins({what, ctrl_->tcp(), false, station_});
  startArm(what);
  return ActionStatus::Running;
}

ActionStatus Robot::pushSpeed(double scale, vm::ErrorText& err) {
  auto st = ctrl_->speed().push(scale);
  return st ? ActionStatus::Succeeded : failWith(err, st);
}

ActionStatus Robot::popSpeed(vm::ErrorText& err) {
  auto st = ctrl_->speed().pop();
  return st ? ActionStatus::Succeeded : failWith(err, st);
}

// The arm's control loop: a controller step, then the period passes.
ActionStatus Robot::stepArm(double until, vm::ErrorText& err) {
  while (time() < until) {
    const ActionStatus st = ctrl_->step();
    hw_->clock.elapse(Loop::Arm, cfg_.armDt);
    if (cfg_.record && time() - lastTcpSample_ >= 0.02) {
      armLog_.back().tcp.push_back(ctrl_->tcp().translation());
      lastTcpSample_ = time();
    }
    if (st == ActionStatus::Running) continue;
    armLog_.back().end = time();
    act_ = Act::None;
    if (hw_->observer) hw_->observer->armMotionEnded(st == ActionStatus::Succeeded);
    if (st == ActionStatus::Failed) {
      // a tube the gripper no longer holds fell: it is in no place the robot knows
      if (tracker_.held() != SampleTracker::kNone && !hw_->gripper.read().grasped) tracker_.lost();
      readDeviceReports();
      err.format("%s (the arm at %s)", ctrl_->message(), where(station_).c_str());
      return ActionStatus::Failed;
    }
    return armEnded(err);
  }
  return ActionStatus::Running;
}

ActionStatus Robot::armEnded(vm::ErrorText& err) {
  const bool ok = trackInventory(err);
  readDeviceReports();
  return ok ? ActionStatus::Succeeded : ActionStatus::Failed;
}

// ------------------------------------------------------------------------------------------ vision

// A look is handed to the vision worker (it takes none of the robot's time; the camera's exposure
// does) and collected by poll(); a model look tells the robot where the device is.
ActionStatus Robot::startLook(bool model, ActionStatus begun) {
  lookModel_ = model;
  if (begun == ActionStatus::Running) act_ = Act::Look;
  return begun;
}

ActionStatus Robot::finishLook(vm::ErrorText& err) {
  const ActionStatus st = looks_->poll(time(), err);
  if (st == ActionStatus::Running) return st;
  act_ = Act::None;
  if (st == ActionStatus::Succeeded && lookModel_) {
    // The robot now knows where the device is (its inventory's places follow it): the tool at the
    // look, the displacement seen, and back up from the viewing height to the labels.
    devs_[lookDev_].seenFrame = ctrl_->tcp() * lookOut_->pose * lift(kCamHeight);
    devs_[lookDev_].seen = true;
  }
  return st;
}

ActionStatus Robot::lookForModel(uint32_t device, builtins::Displacement& out, vm::ErrorText& err) {
  const Dev& want = devs_[device];
  if (!looks_->knowsModel(want.model)) {
    err.format("centermodel: device '%s' has no vision model '%s' in %s", want.name.c_str(), want.model.c_str(), cfg_.modelDir.c_str());
    return ActionStatus::Failed;
  }
  lookDev_ = static_cast<int>(device);
  lookOut_ = &out;
  if (hw_->observer) hw_->observer->lookBegins(true);
  return startLook(true, looks_->beginModel(want.name, want.model, out, err));
}

ActionStatus Robot::lookForRegion(uint32_t color, builtins::Displacement& out, vm::ErrorText& err) {
  const std::string_view station = station_ >= 0 ? std::string_view(devs_[station_].name) : std::string_view("nowhere");
  if (hw_->observer) hw_->observer->lookBegins(false);
  return startLook(false, looks_->beginRegion(prog_->colors[color].name, station, out, err));
}

ActionStatus Robot::lookForSlot(uint32_t device, bool full, builtins::Displacement& out, vm::ErrorText& err) {
  const Dev& d = devs_[device];
  const int dev = static_cast<int>(device);
  if (full && !d.places.empty() && tracker_.holdsNone(dev)) {
    err.format("selectslot %s FULL: %s holds no tube by the inventory (%s)%s", d.name.c_str(), d.name.c_str(), tracker_.origin().c_str(),
               tracker_.declaredEmpty(dev) ? ", which declares it empty" : "");
    return ActionStatus::Failed;
  }
  if (d.kind == "rack" && looks_->knowsModel(d.model)) {  // the camera sees which slots hold a tube
    lookDev_ = dev;
    if (hw_->observer) hw_->observer->lookBegins(false);
    return startLook(false, looks_->beginSlot(d.name, d.model, full, out, err));
  }
  // Places the camera cannot see (under a lid): the robot's inventory says which are free or full,
  // the device block where they are in the device's frame; the scripts compose that with the frame
  // they measured (dev * d * s * grip).
  const Eigen::Isometry3d* grip = d.frame("grip");
  if (const int p = tracker_.firstPlace(dev, full); p != SampleTracker::kNone) {
    out.pose = planarPart(tracker_.placeGrip(dev, p) * (grip ? grip->inverse() : Eigen::Isometry3d::Identity()));
    return ActionStatus::Succeeded;
  }
  err.format("selectslot: %s has no %s place by the inventory (%s; %zu places)", d.name.c_str(), full ? "full" : "free", tracker_.origin().c_str(),
             d.places.size());
  return ActionStatus::Failed;
}

// ------------------------------------------------------------------------------------------ platform

ActionStatus Robot::beginDrive(const std::string& target, int device, const Result<>& started, vm::ErrorText& err) {
  if (!started) {
    err.format("mobile %s%s: %s", device >= 0 ? "move " : "", target.c_str(), started.error().message.c_str());
    return ActionStatus::Failed;
  }
  DriveRecord r;
  r.start = time();
  r.target = target;
  for (const auto& p : platform_->path().points) r.path.emplace_back(p.x(), p.y());
  driveLog_.push_back(std::move(r));
  for (Dev& d : devs_) d.seen = false;  // what the camera measured was relative to this stop
  station_ = -1;
  driveTarget_ = device;
  driveSamples_ = 0;
  act_ = Act::Platform;
  if (hw_->observer) hw_->observer->driveBegins(device, platform_->path());
  return ActionStatus::Running;
}

ActionStatus Robot::beginDriveTo(uint32_t device, vm::ErrorText& err) {
  const Dev& d = devs_[device];
  if (!d.hasStation) {
    err.format("mobile move: device '%s' has no station", d.name.c_str());
    return ActionStatus::Failed;
  }
  if (ctrl_->busy() || !parked()) {
    err.format("mobile move %s: the arm is not in its park position (arm retreat first)", d.name.c_str());
    return ActionStatus::Failed;
  }
  if (docked()) {
    std::string charger = "the charger";
    for (const Dev& c : devs_)
      if (c.kind == "charger") charger = c.name;
    err.format("mobile move %s: the platform is docked at %s (back off with mobile forward first)", d.name.c_str(), charger.c_str());
    return ActionStatus::Failed;
  }
  return beginDrive(d.name, static_cast<int>(device), platform_->startMove(d.name), err);
}

ActionStatus Robot::beginDriveForward(double distance, vm::ErrorText& err) {
  if (ctrl_->busy() || !parked()) {
    err.set("mobile forward: the arm is not in its park position (arm retreat first)");
    return ActionStatus::Failed;
  }
  return beginDrive(formatText("forward %.2f m", distance), -1, platform_->startForward(distance), err);
}

// The platform's control loop: the period passes (the drive, gyro and scanners run), then the
// controller reads them and commands the drive.
ActionStatus Robot::stepPlatform(double until, vm::ErrorText& err) {
  const double dt = cfg_.platformDt;
  DriveRecord& rec = driveLog_.back();
  while (time() < until) {
    hw_->clock.elapse(Loop::Platform, dt);
    const ActionStatus st = platform_->step(dt);
    if (cfg_.record && ++driveSamples_ % 10 == 0) rec.estimate.emplace_back(platform_->pose().x, platform_->pose().y);
    if (st == ActionStatus::Running) continue;
    rec.end = time();
    act_ = Act::None;
    if (hw_->observer) hw_->observer->driveEnded(st == ActionStatus::Succeeded);
    if (st == ActionStatus::Failed) {
      // come to rest: the drive stops itself without commands
      for (int i = 0; i < 200 && platform_->wheelsTurning(); ++i) {
        hw_->clock.elapse(Loop::Platform, dt);
        platform_->step(dt);
      }
      reported_ = pose3(platform_->pose());
      err.format("mobile %s%s: %s; the platform stopped at %.2f m %.2f m", driveTarget_ >= 0 ? "move " : "", rec.target.c_str(), platform_->failure(),
                 platform_->pose().x, platform_->pose().y);
      return ActionStatus::Failed;
    }
    if (driveTarget_ < 0) {
      reported_ = pose3(platform_->pose());
      return ActionStatus::Succeeded;
    }
    const platform::Deviation& dev = platform_->deviation();
    reported_ = pose3(dev.estimate);
    rec.dx = dev.dx;
    rec.dy = dev.dy;
    rec.dphi = dev.dphi;
    station_ = driveTarget_;
    if (devs_[station_].kind == "charger" && !docked()) {
      err.format("mobile move %s: the charging contacts did not close (by its estimate the platform stopped %.1f mm, %.2f deg off the dock)",
                 devs_[station_].name.c_str(), std::hypot(dev.dx, dev.dy) * 1e3, dev.dphi / kDeg);
      return ActionStatus::Failed;
    }
    return ActionStatus::Succeeded;
  }
  return ActionStatus::Running;
}

// ------------------------------------------------------------------------------------------ extras

ActionStatus Robot::beginWait(double seconds, vm::ErrorText&) {
  act_ = Act::Wait;
  waitUntil_ = time() + seconds;
  return ActionStatus::Running;
}

ActionStatus Robot::beginReadBarcode(uint32_t device, vm::ErrorText& err) {
  const Dev& d = devs_[device];
  if (d.kind != "scanner" || !d.frame("window")) {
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
  barcodeTurning_ = false;
  hw_->barcode.trigger();
  act_ = Act::Barcode;
  return ActionStatus::Running;
}

// Reads through the barcode backend: trigger, wait for its answer, and after a no-read turn the
// tube to the next orientation and trigger again, up to kBarcodeTries reads.
ActionStatus Robot::stepBarcode(double until, vm::ErrorText& err) {
  using Read = BarcodeScanner::Read;
  if (barcodeTurning_) {
    const ActionStatus s = stepArm(until, err);
    if (s != ActionStatus::Succeeded) return s;
    act_ = Act::Barcode;
    barcodeTurning_ = false;
    hw_->barcode.trigger();
    return ActionStatus::Running;
  }
  const Dev& d = devs_[barcodeDev_];
  char code[64];
  Read read;
  // the scanner answers in its own time; the clock runs in platform periods meanwhile
  while ((read = hw_->barcode.poll(code, sizeof code)) == Read::Pending) {
    if (time() >= until) return ActionStatus::Running;
    hw_->clock.elapse(Loop::Idle, std::min(cfg_.platformDt, until - time()));
  }
  ++barcodeTries_;
  if (read == Read::Fault) {
    char why[160];
    hw_->barcode.healthDetail(why, sizeof why);
    act_ = Act::None;
    err.format("readbarcode %s: the scanner fails: %s", d.name.c_str(), why);
    return ActionStatus::Failed;
  }
  if (read == Read::Code) {
    const int held = tracker_.held();
    scans_.push_back({time(), d.name, code, held != SampleTracker::kNone ? tracker_.tube(held).contents : std::string(), barcodeTries_});
    note(formatText("scanner read %s after %d tries", code, barcodeTries_));
    act_ = Act::None;
    return ActionStatus::Succeeded;
  }
  const bool givingUp = barcodeTries_ >= kBarcodeTries;
  if (hw_->observer) hw_->observer->barcodeMissed(givingUp);
  if (givingUp) {
    act_ = Act::None;
    err.format("readbarcode %s: no barcode read in %d tries", d.name.c_str(), barcodeTries_);
    return ActionStatus::Failed;
  }
  // turn the tube about its axis to the next of 0, +30, -30, +60, ... +180 deg and read again;
  // an orientation the arm cannot reach is skipped
  Result<> st = Error{ErrorCode::Refused, "no orientation reachable"};
  Eigen::Isometry3d turned = barcodeStart_;
  for (int k = 0; k < 12 && !st.ok(); ++k) {
    const int i = (barcodeTries_ + k) % 12;
    const double offset = (i % 2 ? 1 : -1) * 30 * kDeg * ((i + 1) / 2);
    turned = barcodeStart_ * planar(0, 0, offset);
    st = ctrl_->startMove(turned);
    if (!st.ok()) ++barcodeTries_;
  }
  if (!st.ok()) {
    act_ = Act::None;
    err.format("readbarcode %s: cannot turn the tube: %s", d.name.c_str(), st.error().message.c_str());
    return ActionStatus::Failed;
  }
  if (hw_->observer) hw_->observer->armMotionBegins({"move", turned, false, station_});
  startArm("move");
  act_ = Act::Barcode;
  barcodeTurning_ = true;
  return ActionStatus::Running;
}

ActionStatus Robot::poll(vm::ErrorText& err) {
  const double until = time() + cfg_.chunk;
  switch (act_) {
    case Act::None: return ActionStatus::Succeeded;
    case Act::Planning: return pollPlanning(until, err);
    case Act::Look: return finishLook(err);
    case Act::Arm: return stepArm(until, err);
    case Act::Platform: return stepPlatform(until, err);
    case Act::Barcode: return stepBarcode(until, err);
    case Act::Wait:  // one chunk per poll: a paced loop paces the wait like any motion
      if (waitUntil_ - time() > cfg_.chunk) {
        hw_->clock.elapse(Loop::Idle, cfg_.chunk);
        return ActionStatus::Running;
      }
      hw_->clock.elapse(Loop::Idle, std::max(0.0, waitUntil_ - time()));
      act_ = Act::None;
      return ActionStatus::Succeeded;
  }
  return ActionStatus::Failed;
}

void Robot::halt() {
  if (!ctrl_) return;  // not bound: nothing runs
  // A controlled stop of whatever runs, stepped to rest; then brakes on. A plan or a look in
  // flight is dropped: nothing moved for it.
  if (act_ == Act::Planning) ctrl_->cancelPlan();
  if (act_ == Act::Look) looks_->cancel();
  if (act_ == Act::Arm || (act_ == Act::Barcode && barcodeTurning_)) {
    ctrl_->halt();
    for (int i = 0; i < 5000 && ctrl_->busy(); ++i) {
      ctrl_->step();
      hw_->clock.elapse(Loop::Arm, cfg_.armDt);
    }
    if (hw_->observer) hw_->observer->armMotionEnded(false);
  }
  if (act_ == Act::Platform) {
    platform_->halt();
    for (int i = 0; i < 500; ++i) {  // until the controller stopped and the wheels came to rest
      hw_->clock.elapse(Loop::Platform, cfg_.platformDt);
      if (platform_->step(cfg_.platformDt) != ActionStatus::Running && !platform_->wheelsTurning()) break;
    }
    reported_ = pose3(platform_->pose());
    if (hw_->observer) hw_->observer->driveEnded(false);
  }
  act_ = Act::None;
  if (!ctrl_->busy()) (void)ctrl_->armStop();
  readDeviceReports();
}

// Notices for the operator, as they happened (an obstacle on the path, ...).
bool Robot::nextNotice(builtins::Notice& out) {
  if (notices_.empty()) return false;
  out.set(notices_.front());
  notices_.pop_front();
  return true;
}

// What the sensors say: the gripper's width tells a nunc tube from a CEDEX cup, the charger's
// contacts tell docking, the arm's joint encoders and brakes tell the park position.
builtins::Sensed Robot::sense() const {
  builtins::Sensed s;
  if (!ctrl_) return s;  // not bound: the sensors say nothing
  const arm::GripperReading g = hw_->gripper.read();
  s.gripperHolds = !g.grasped ? std::string() : std::string(g.width < kCupOrTubeWidth ? "cedex" : "nunc");
  s.dockedAtCharger = docked();
  s.armParked = parked() && brakesOn();
  return s;
}

}  // namespace labseq::robot
