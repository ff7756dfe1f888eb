#pragma once
// The robot's looks through its camera (docs/vision.md): confirmmodel and centermodel, centerregion
// and selectslot. Each is handed to the vision worker (vision::LookWorker) and collected at a later
// poll, so the loop never waits for a frame. It knows only the camera and the engine: what the
// model match, the region or the slot selection says is all it learns. With a snapshot folder it
// keeps every look as a picture with what the engine found (the dry run's report).
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "builtins/robot.hpp"
#include "devices/common/action_status.hpp"

namespace labseq::vision {
class Camera;
class LookWorker;
class VisionEngine;
struct YuvFrame;
}  // namespace labseq::vision

namespace labseq::robot {

// What the vision engine found in a look, in the image's luma pixels (for the report's overlay).
struct SnapshotRegion {
  double x = 0, y = 0, area = 0;  // centre of gravity and area
  std::string color;
};

struct Snapshot {  // a vision look, for the report
  double time = 0;
  std::string device;
  std::string what;   // the kind of look: "model" (centermodel, confirmmodel), "region" (centerregion), "slot" (selectslot)
  std::string file;   // the PNG written to the snapshot folder
  int width = 0, height = 0;                 // of the image
  std::vector<SnapshotRegion> regions;       // every region the engine found
  std::vector<Eigen::Vector2d> modelPoints;  // the wanted model's points where the match put them (empty: no match)
  Eigen::Vector2d target{-1, -1};            // centerregion: the region it centres; selectslot: the chosen slot (image px)
  std::string result;                        // "LSE 0.42 px", "slot 3" or the engine's refusal
  bool ok = false;
};

class Looks {
 public:
  // snapshotDir empty: no pictures are kept.
  Looks(vision::VisionEngine& engine, vision::Camera& camera, std::string snapshotDir);
  ~Looks();  // a look still in flight finishes first
  Looks(const Looks&) = delete;
  Looks& operator=(const Looks&) = delete;

  bool knowsModel(std::string_view model) const;
  // Each begins one look and returns Running, or Failed at once with why (an earlier look still in
  // flight). The views must stay valid until the look is collected; `out` receives the answer.
  // where: the station the robot stands at, to name a region look.
  ActionStatus beginModel(std::string_view device, std::string_view model, builtins::Displacement& out, vm::ErrorText& err);
  ActionStatus beginRegion(std::string_view color, std::string_view where, builtins::Displacement& out, vm::ErrorText& err);
  ActionStatus beginSlot(std::string_view device, std::string_view model, bool full, builtins::Displacement& out, vm::ErrorText& err);
  // Running while the worker looks; then Succeeded (the answer is in `out`) or Failed with why
  // (also when no look is in flight). now: the robot's time, for the snapshot. With a snapshot
  // folder the picture is analysed and written here, on the polling thread: the dry run's report
  // asks for it; a server has no snapshot folder.
  ActionStatus poll(double now, vm::ErrorText& err);
  void cancel();      // drops the look in flight: nothing moved for it
  void wait() const;  // blocks until no look is in flight (the dry run's loop, never a realtime thread)
  bool busy() const;

  const std::vector<Snapshot>& snapshots() const { return snapshots_; }

 private:
  enum class Kind : uint8_t { Model, Region, Slot };
  ActionStatus start(Kind kind, bool submitted, std::string_view device, std::string_view target, bool full, builtins::Displacement& out,
                     vm::ErrorText& err);
  ActionStatus finishModel(double now, vm::ErrorText& err);
  ActionStatus finishRegion(double now, vm::ErrorText& err);
  ActionStatus finishSlot(double now, vm::ErrorText& err);
  void keep(Snapshot s, double now, const vision::YuvFrame& frame);

  vision::VisionEngine& engine_;
  vision::Camera& camera_;
  std::string snapshotDir_;
  std::unique_ptr<vision::LookWorker> worker_;
  std::vector<Snapshot> snapshots_;
  // the look in flight: its kind, the device (or the station, for a region), the model or color
  Kind kind_ = Kind::Model;
  std::string_view device_, target_;
  bool full_ = false;
  builtins::Displacement* out_ = nullptr;
};

}  // namespace labseq::robot
