#include "builtins/standard.hpp"

namespace labseq::builtins {

namespace {

using vm::ActionSlot;
using vm::ArgKind;
using vm::CallContext;
using vm::ParamSpec;
using vm::Signature;

// Lint and disasm register the table without a robot: invoking then fails with a clear reason.
ActionStatus refuseWithoutRobot(const CallContext& c, ActionSlot&) {
  c.error().set("no robot is connected: this runtime can only check scripts");
  return ActionStatus::Failed;
}

ActionStatus poll(const CallContext& c, ActionSlot&) {
  return c.self<Robot>().poll(c.error());
}

void halt(const CallContext& c, ActionSlot&) { c.self<Robot>().halt(); }

// --- arm -----------------------------------------------------------------------------------
ActionStatus armStart(const CallContext& c, ActionSlot&) { return c.self<Robot>().armStart(c.error()); }
ActionStatus armStop(const CallContext& c, ActionSlot&) { return c.self<Robot>().armStop(c.error()); }

ActionStatus armApproach(const CallContext& c, ActionSlot&) {
  Eigen::Isometry3d t;
  if (!c.pose(0, t)) return ActionStatus::Failed;
  return c.self<Robot>().beginApproach(t, c.error());
}

ActionStatus armRetreat(const CallContext& c, ActionSlot&) {
  Eigen::Isometry3d t;
  if (!c.pose(0, t)) return ActionStatus::Failed;
  return c.self<Robot>().beginRetreat(t, c.error());
}

ActionStatus move(const CallContext& c, ActionSlot&) {
  Eigen::Isometry3d t;
  if (!c.pose(0, t)) return ActionStatus::Failed;
  return c.self<Robot>().beginMove(t, false, c.error());
}

ActionStatus movej(const CallContext& c, ActionSlot&) {
  Eigen::Isometry3d t;
  if (!c.pose(0, t)) return ActionStatus::Failed;
  return c.self<Robot>().beginMove(t, true, c.error());
}

// circle a b c poseq: an arc from poseq*a through poseq*b to poseq*c.
ActionStatus circle(const CallContext& c, ActionSlot&) {
  Eigen::Isometry3d base;
  if (!c.pose(3, base)) return ActionStatus::Failed;
  return c.self<Robot>().beginCircle(base * c.trsf(0), base * c.trsf(1), base * c.trsf(2), c.error());
}

ActionStatus fmove(const CallContext& c, ActionSlot&) {
  int ctrl = c.find(ArgKind::ForceCtrl), abort = c.find(ArgKind::ForceAbort), target = c.find(ArgKind::Poseq);
  Eigen::Isometry3d t;
  if (!c.pose(target, t)) return ActionStatus::Failed;
  return c.self<Robot>().beginForceMove(t, ctrl >= 0 ? &c.force(ctrl) : nullptr, abort >= 0 ? &c.force(abort) : nullptr, c.error());
}

ActionStatus openGripper(const CallContext& c, ActionSlot&) { return c.self<Robot>().beginGripper(false, c.error()); }
ActionStatus closeGripper(const CallContext& c, ActionSlot&) { return c.self<Robot>().beginGripper(true, c.error()); }

ActionStatus pushspeed(const CallContext& c, ActionSlot&) {
  double scale = c.number(0);
  if (!(scale > 0 && scale <= 1.0)) {
    c.error().format("pushspeed %g: the scale must be greater than 0 and at most 1", scale);
    return ActionStatus::Failed;
  }
  return c.self<Robot>().pushSpeed(scale, c.error());
}

ActionStatus popspeed(const CallContext& c, ActionSlot&) { return c.self<Robot>().popSpeed(c.error()); }

// --- vision ----------------------------------------------------------------------------------
// A look may answer Running (the robot looks off its loop thread): the displacement it writes
// then lives in the action's slot until poll() says Succeeded.

// centerregion / centermodel: look, correct the transform, move there, look again, until the
// displacement is within tolerance or the tries are used up.
struct Centering {
  int tries;
  bool moving;
  bool looking;  // the look answered Running: d is filled when poll() succeeds
  uint32_t target;
  bool model;
  Displacement d;
};

ActionStatus centerCorrect(const CallContext& c, ActionSlot& slot);

ActionStatus centerLook(const CallContext& c, ActionSlot& slot) {
  auto& st = slot.as<Centering>();
  Robot& r = c.self<Robot>();
  st.d = Displacement{};
  ActionStatus s = st.model ? r.lookForModel(st.target, st.d, c.error()) : r.lookForRegion(st.target, st.d, c.error());
  if (s == ActionStatus::Failed) return s;
  if (s == ActionStatus::Running) {
    st.looking = true;
    return s;
  }
  return centerCorrect(c, slot);
}

// What a finished look saw: done when within tolerance, else correct the transform and move.
ActionStatus centerCorrect(const CallContext& c, ActionSlot& slot) {
  auto& st = slot.as<Centering>();
  Robot& r = c.self<Robot>();
  const Displacement& d = st.d;
  double dist = d.pose.translation().norm();
  double angle = Eigen::AngleAxisd(d.pose.linear()).angle();
  if (dist <= r.centerTolerance() && angle <= r.centerToleranceAngle()) return ActionStatus::Succeeded;
  if (++st.tries > r.centerMaxTries()) {
    c.error().format("%s: still %.2f mm and %.2f deg off after %d tries (tolerance %.2f mm, %.2f deg; LSE %.2f)",
                     st.model ? "centermodel" : "centerregion", dist * 1e3, angle * 57.29577951308232, r.centerMaxTries(),
                     r.centerTolerance() * 1e3, r.centerToleranceAngle() * 57.29577951308232, d.lse);
    return ActionStatus::Failed;
  }
  Eigen::Isometry3d& t = c.trsf(1);
  t = t * d.pose;
  Eigen::Isometry3d goal;
  if (!c.pose(2, goal)) return ActionStatus::Failed;
  st.moving = true;
  return r.beginMove(goal, false, c.error());
}

ActionStatus centerStart(const CallContext& c, ActionSlot& slot, bool model) {
  auto& st = slot.as<Centering>();
  st = Centering{0, false, false, model ? c.device(0) : c.color(0), model, Displacement{}};
  return centerLook(c, slot);
}

ActionStatus centerregion(const CallContext& c, ActionSlot& slot) { return centerStart(c, slot, false); }
ActionStatus centermodel(const CallContext& c, ActionSlot& slot) { return centerStart(c, slot, true); }

ActionStatus centerRunning(const CallContext& c, ActionSlot& slot) {
  auto& st = slot.as<Centering>();
  ActionStatus s = c.self<Robot>().poll(c.error());
  if (s != ActionStatus::Succeeded) return s;
  if (st.looking) {
    st.looking = false;
    return centerCorrect(c, slot);
  }
  st.moving = false;
  return centerLook(c, slot);
}

// confirmmodel and selectslot: one look; its displacement goes to the transform parameter.
ActionStatus confirmmodel(const CallContext& c, ActionSlot& slot) {
  auto& d = slot.as<Displacement>();
  d = Displacement{};
  ActionStatus s = c.self<Robot>().lookForModel(c.device(0), d, c.error());
  if (s == ActionStatus::Succeeded) c.trsf(1) = d.pose;
  return s;
}

ActionStatus confirmRunning(const CallContext& c, ActionSlot& slot) {
  ActionStatus s = c.self<Robot>().poll(c.error());
  if (s == ActionStatus::Succeeded) c.trsf(1) = slot.as<Displacement>().pose;
  return s;
}

ActionStatus selectslot(const CallContext& c, ActionSlot& slot) {
  auto& d = slot.as<Displacement>();
  d = Displacement{};
  ActionStatus s = c.self<Robot>().lookForSlot(c.device(0), c.keyword(1) == 1, d, c.error());
  if (s == ActionStatus::Succeeded) c.trsf(2) = d.pose;
  return s;
}

ActionStatus selectRunning(const CallContext& c, ActionSlot& slot) {
  ActionStatus s = c.self<Robot>().poll(c.error());
  if (s == ActionStatus::Succeeded) c.trsf(2) = slot.as<Displacement>().pose;
  return s;
}

// --- platform --------------------------------------------------------------------------------
ActionStatus mobileMove(const CallContext& c, ActionSlot&) { return c.self<Robot>().beginDriveTo(c.device(0), c.error()); }
ActionStatus mobileForward(const CallContext& c, ActionSlot&) { return c.self<Robot>().beginDriveForward(c.number(0), c.error()); }

// --- extras ----------------------------------------------------------------------------------
ActionStatus wait(const CallContext& c, ActionSlot&) {
  if (c.number(0) < 0) {
    c.error().set("wait: the time must not be negative");
    return ActionStatus::Failed;
  }
  return c.self<Robot>().beginWait(c.number(0), c.error());
}

ActionStatus message(const CallContext& c, ActionSlot&) {
  c.self<Robot>().message(c.text(0));
  return ActionStatus::Succeeded;
}

ActionStatus failCommand(const CallContext& c, ActionSlot&) {
  c.error().format("fail: %.*s", static_cast<int>(c.text(0).size()), c.text(0).data());
  return ActionStatus::Failed;
}

ActionStatus readbarcode(const CallContext& c, ActionSlot&) { return c.self<Robot>().beginReadBarcode(c.device(0), c.error()); }

ParamSpec p(ArgKind k, const char* label, bool optional = false) { return ParamSpec{k, label, optional, {}}; }

}  // namespace

void registerStandard(vm::BuiltinTable& table, Robot* robot) {
  using K = ArgKind;
  // `running` is null for a command that completes in start().
  auto add = [&](Signature sig, vm::StartFn start, vm::RunningFn running) {
    vm::Builtin b;
    b.signature = std::move(sig);
    b.start = robot ? start : refuseWithoutRobot;
    if (robot && running) {
      b.running = running;
      b.halted = halt;
    }
    b.self = robot;
    table.add(std::move(b));
  };
  const uint8_t M = vm::kMoves;
  add({"open", {}, M, "open the gripper"}, openGripper, poll);
  add({"close", {}, M, "close the gripper"}, closeGripper, poll);
  add({"pushspeed", {p(K::Number, "scale")}, vm::kPushSpeed, "push the current speed and set it to current speed times scale"}, pushspeed, nullptr);
  add({"popspeed", {}, vm::kPopSpeed, "restore the speed from before the matching pushspeed"}, popspeed, nullptr);
  add({"move", {p(K::Poseq, "target")}, M, "move the arm in a Cartesian straight line to the position equation"}, move, poll);
  add({"movej", {p(K::Poseq, "target")}, M, "move the arm joint-interpolated to the position equation"}, movej, poll);
  add({"centerregion", {p(K::Color, "color"), p(K::Trsf, "transform to correct"), p(K::Poseq, "camera pose")}, M,
       "center over the centermost region of a color by changing the transform in the position equation"}, centerregion, centerRunning);
  add({"confirmmodel", {p(K::Device, "device"), p(K::Trsf, "displacement")}, 0,
       "confirm the device's model against all models and set the transform to its displacement"}, confirmmodel, confirmRunning);
  add({"centermodel", {p(K::Device, "device"), p(K::Trsf, "transform to correct"), p(K::Poseq, "camera pose")}, M,
       "center on the device's model by successively correcting the transform in the position equation"}, centermodel, centerRunning);
  add({"fmove", {p(K::ForceCtrl, "force control", true), p(K::ForceAbort, "force limits", true), p(K::Poseq, "target")}, M,
       "move in a straight line under force control and/or force limits"}, fmove, poll);
  ParamSpec flags = p(K::Keyword, "FREE|FULL");
  flags.keywords = {"FREE", "FULL"};
  add({"selectslot", {p(K::Device, "device"), flags, p(K::Trsf, "displacement")}, 0,
       "set the transform to the displacement of a free or full slot of the device"}, selectslot, selectRunning);
  add({"circle", {p(K::Trsf, "start"), p(K::Trsf, "via"), p(K::Trsf, "end"), p(K::Poseq, "reference")}, M,
       "move along the arc from reference*start through reference*via to reference*end"}, circle, poll);
  add({"mobile move", {p(K::Device, "device")}, M | vm::kDrives, "drive the platform to the device's station"}, mobileMove, poll);
  add({"mobile forward", {p(K::Length, "distance")}, M | vm::kDrives, "drive the platform straight by the distance (negative: backwards)"}, mobileForward, poll);
  add({"arm start", {}, M, "start the arm by releasing the brakes"}, armStart, poll);
  add({"arm stop", {}, 0, "stop the arm by engaging the brakes"}, armStop, poll);
  add({"arm approach", {p(K::Poseq, "target")}, M, "unfold from the park position into the best joint configuration for the target"}, armApproach, poll);
  add({"arm retreat", {p(K::Poseq, "from")}, M, "retreat from the target and fold into the park position"}, armRetreat, poll);
  add({"wait", {p(K::Time, "time")}, 0, "wait for a time (a centrifuge run, a settling liquid)"}, wait, poll);
  add({"message", {p(K::String, "text")}, 0, "tell the operator something; the journal keeps it"}, message, nullptr);
  add({"fail", {p(K::String, "reason")}, 0, "stop the invocation with a reason"}, failCommand, nullptr);
  add({"readbarcode", {p(K::Device, "scanner")}, M, "read the barcode of the held tube at the scanner, moving it a little if needed"}, readbarcode, poll);
  // What pushspeed and wait refuse at run time, for the checker to refuse first.
  table.setRange("pushspeed", 0, vm::Range::overAtMost(0, 1));
  table.setRange("wait", 0, vm::Range::atLeast(0));
  registerDeviceKeys(table);
}

void registerDeviceKeys(vm::BuiltinTable& table) {
  using units::Dimension;
  // The kinds the simulated lab gives a behaviour (docs/lab.md); the quantities SimRobot::setup reads.
  table.addDeviceKey({"kind", false, Dimension::None, {"rack", "sampler", "pipette", "centrifuge", "cedex", "fridge", "scanner", "waste", "charger"}});
  for (const char* key : {"model", "slots"}) table.addDeviceKey(key);
  table.addDeviceKey({"clearance", true, Dimension::Length, {}});
  table.addDeviceKey({"runtime", true, Dimension::Time, {}});
  for (const char* key : {"capacity", "surface"}) table.addDeviceKey(key);
  table.addDeviceKey({"window", true, Dimension::Length, {}});
}

}  // namespace labseq::builtins
