#pragma once
// A vision look off the caller's thread: grab one frame from a camera and run the engine on it
// (centerregion, confirmmodel, selectslot) on a worker thread, so that a server's 10 ms loop only
// hands the look over and collects it. One look at a time, in one preallocated slot
// (devices/common/worker_slot.hpp); while a look is in flight the engine and the camera belong
// to the worker: do not touch them (nor the target's text) until poll() leaves Running.
#include <optional>
#include <string_view>

#include <Eigen/Geometry>

#include "devices/common/action_status.hpp"
#include "devices/common/result.hpp"
#include "devices/common/worker_slot.hpp"
#include "devices/vision/camera.hpp"
#include "devices/vision/engine.hpp"

namespace labseq::vision {

enum class LookKind : uint8_t { Model, Region, Slot };

// What a look found: the frame and the engine's answer of its kind (the other two stay empty).
struct LookOutcome {
  Result<> grabbed;  // the camera's refusal: then frame and answers are empty
  YuvFrame frame;
  std::optional<Result<Confirmation>> model;
  std::optional<Result<Eigen::Isometry3d>> region;
  std::optional<Result<SlotSelection>> slot;
};

class LookWorker {
 public:
  explicit LookWorker(VisionEngine& engine) { slot_.job().engine = &engine; }

  // Each hands one look to the worker; false (nothing happens) while a look is still in flight,
  // which after cancel() can be a moment. `target` must stay valid until the look is collected.
  bool confirmModel(Camera& camera, std::string_view device) { return submit(LookKind::Model, camera, device, SlotState::Free); }
  bool centerRegion(Camera& camera, std::string_view color) { return submit(LookKind::Region, camera, color, SlotState::Free); }
  bool selectSlot(Camera& camera, std::string_view device, SlotState state) { return submit(LookKind::Slot, camera, device, state); }

  bool busy() const { return !slot_.free(); }
  // Running while the worker looks; Succeeded: outcome() (and the engine's regions() of this
  // frame) are ready until the next look; Idle: nothing asked, or cancelled.
  ActionStatus poll() const { return slot_.poll(); }
  const LookOutcome& outcome() const { return slot_.job().out; }
  void cancel() { slot_.cancel(); }
  // Blocks until no look is in flight (the dry run's loop; never a realtime thread).
  void wait() const { slot_.wait(); }

 private:
  struct Job {
    VisionEngine* engine = nullptr;
    Camera* camera = nullptr;
    LookKind kind = LookKind::Model;
    std::string_view target;
    SlotState state = SlotState::Free;
    LookOutcome out;
    void run();
  };
  bool submit(LookKind kind, Camera& camera, std::string_view target, SlotState state);

  WorkerSlot<Job> slot_;
};

}  // namespace labseq::vision
