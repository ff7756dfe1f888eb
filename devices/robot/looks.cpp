#include "devices/robot/looks.hpp"

#include <cmath>
#include <cstdio>

#include "devices/vision/camera.hpp"
#include "devices/vision/engine.hpp"
#include "devices/vision/image_io.hpp"
#include "devices/vision/look_worker.hpp"

namespace labseq::robot {

namespace {
constexpr const char* kBusy = "vision: the camera is still busy with a cancelled look; look again";
}

Looks::Looks(vision::VisionEngine& engine, vision::Camera& camera, std::string snapshotDir)
    : engine_(engine), camera_(camera), snapshotDir_(std::move(snapshotDir)), worker_(std::make_unique<vision::LookWorker>(engine)) {}

Looks::~Looks() = default;

bool Looks::knowsModel(std::string_view model) const { return engine_.matcher().find(model) >= 0; }
bool Looks::busy() const { return worker_->busy(); }
void Looks::cancel() { worker_->cancel(); }
void Looks::wait() const { worker_->wait(); }

ActionStatus Looks::start(Kind kind, bool submitted, std::string_view device, std::string_view target, bool full, builtins::Displacement& out,
                          vm::ErrorText& err) {
  if (!submitted) {
    err.set(kBusy);
    return ActionStatus::Failed;
  }
  kind_ = kind;
  device_ = device;
  target_ = target;
  full_ = full;
  out_ = &out;
  return ActionStatus::Running;
}

ActionStatus Looks::beginModel(std::string_view device, std::string_view model, builtins::Displacement& out, vm::ErrorText& err) {
  return start(Kind::Model, worker_->confirmModel(camera_, model), device, model, false, out, err);
}

ActionStatus Looks::beginRegion(std::string_view color, std::string_view where, builtins::Displacement& out, vm::ErrorText& err) {
  return start(Kind::Region, worker_->centerRegion(camera_, color), where, color, false, out, err);
}

ActionStatus Looks::beginSlot(std::string_view device, std::string_view model, bool full, builtins::Displacement& out, vm::ErrorText& err) {
  const vision::SlotState want = full ? vision::SlotState::Full : vision::SlotState::Free;
  return start(Kind::Slot, worker_->selectSlot(camera_, model, want), device, model, full, out, err);
}

ActionStatus Looks::poll(double now, vm::ErrorText& err) {
  const ActionStatus st = worker_->poll();
  if (st == ActionStatus::Running) return ActionStatus::Running;
  if (st != ActionStatus::Succeeded) {  // nothing asked, or the look was cancelled: no answer to read
    err.set("vision: no look in flight");
    return ActionStatus::Failed;
  }
  const vision::LookOutcome& o = worker_->outcome();
  if (!o.grabbed) {
    err.format("camera: %s", o.grabbed.error().message.c_str());
    return ActionStatus::Failed;
  }
  switch (kind_) {
    case Kind::Model: return finishModel(now, err);
    case Kind::Region: return finishRegion(now, err);
    case Kind::Slot: return finishSlot(now, err);
  }
  return ActionStatus::Failed;
}

void Looks::keep(Snapshot s, double now, const vision::YuvFrame& frame) {
  s.time = now;
  char file[512];
  std::snprintf(file, sizeof file, "%s/look%03zu_%s.png", snapshotDir_.c_str(), snapshots_.size(), s.device.c_str());
  s.file = file;
  s.width = frame.width();
  s.height = frame.height();
  for (const vision::Region& g : engine_.regions()) s.regions.push_back({g.x, g.y, g.area, engine_.colors().color(g.color).name});
  if (vision::saveImage(frame, s.file)) snapshots_.push_back(std::move(s));
}

ActionStatus Looks::finishModel(double now, vm::ErrorText& err) {
  const vision::YuvFrame& frame = worker_->outcome().frame;
  const Result<vision::Confirmation>& c = *worker_->outcome().model;
  if (!snapshotDir_.empty()) {
    Snapshot s;
    s.device = std::string(device_);
    s.what = "model";
    s.ok = c.ok();
    s.result = c ? "LSE " + vision::formatPixels(c->lse) : c.error().message;
    // the wanted model where the match put it (also when the match was refused: it shows why)
    if (const int m = engine_.matcher().find(target_); m >= 0 && engine_.analyse(frame).ok())
      for (const vision::DeviceMatch& dm : engine_.ranking())
        if (dm.model == m && dm.found)
          for (const vision::ModelPoint& p : engine_.matcher().model(m).points) s.modelPoints.push_back(engine_.matcher().project(dm.fit, p.x, p.y));
    keep(std::move(s), now, frame);
  }
  if (!c) {
    err.format("device %.*s: %s", static_cast<int>(device_.size()), device_.data(), c.error().message.c_str());
    return ActionStatus::Failed;
  }
  out_->pose = c->displacement;
  out_->lse = c->lse;
  return ActionStatus::Succeeded;
}

ActionStatus Looks::finishRegion(double now, vm::ErrorText& err) {
  const vision::YuvFrame& frame = worker_->outcome().frame;
  const Result<Eigen::Isometry3d>& r = *worker_->outcome().region;
  if (!snapshotDir_.empty()) {
    Snapshot s;
    s.device = std::string(device_);
    s.what = "region";
    s.ok = r.ok();
    s.result = r ? std::string(target_) : r.error().message;
    if (r) {  // the centred region: the one of that color nearest the image centre
      const vision::CameraModel& cm = engine_.camera();
      const int want = engine_.colors().find(target_);
      double best = 1e300;
      for (const vision::Region& g : engine_.regions())
        if (g.color == want && std::hypot(g.x - cm.cx, g.y - cm.cy) < best) {
          best = std::hypot(g.x - cm.cx, g.y - cm.cy);
          s.target = {g.x, g.y};
        }
    }
    keep(std::move(s), now, frame);
  }
  if (!r) {
    err.format("centerregion %.*s at %.*s: %s", static_cast<int>(target_.size()), target_.data(), static_cast<int>(device_.size()), device_.data(),
               r.error().message.c_str());
    return ActionStatus::Failed;
  }
  out_->pose = *r;
  out_->lse = 0;
  return ActionStatus::Succeeded;
}

ActionStatus Looks::finishSlot(double now, vm::ErrorText& err) {
  const vision::YuvFrame& frame = worker_->outcome().frame;
  const Result<vision::SlotSelection>& s = *worker_->outcome().slot;
  if (!snapshotDir_.empty()) {
    Snapshot sn;
    sn.device = std::string(device_);
    sn.what = "slot";
    sn.ok = s.ok();
    if (s) {
      char text[64];
      std::snprintf(text, sizeof text, "%s slot %d", full_ ? "full" : "free", s->slot + 1);
      sn.result = text;
      const vision::Model& m = engine_.matcher().model(engine_.matcher().find(target_));
      for (const vision::ModelPoint& p : m.points) sn.modelPoints.push_back(engine_.matcher().project(s->device.fit, p.x, p.y));
      if (s->slot >= 0 && static_cast<std::size_t>(s->slot) < m.slots.size())
        sn.target = engine_.matcher().project(s->device.fit, m.slots[s->slot].x, m.slots[s->slot].y);
    } else {
      sn.result = s.error().message;
    }
    keep(std::move(sn), now, frame);
  }
  if (!s) {
    err.format("device %.*s: %s", static_cast<int>(device_.size()), device_.data(), s.error().message.c_str());
    return ActionStatus::Failed;
  }
  out_->pose = s->pose;
  return ActionStatus::Succeeded;
}

}  // namespace labseq::robot
