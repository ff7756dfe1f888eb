#include "devices/vision/look_worker.hpp"

namespace labseq::vision {

bool LookWorker::submit(LookKind kind, Camera& camera, std::string_view target, SlotState state) {
  if (busy()) return false;
  Job& j = slot_.job();
  j.camera = &camera;
  j.kind = kind;
  j.target = target;
  j.state = state;
  camera.expose();  // the picture shows the scene now, not when the worker gets to it
  return slot_.submit();
}

// On the worker thread: everything that allocates (the frame, the engine's answer) happens here.
void LookWorker::Job::run() {
  out.model.reset();
  out.region.reset();
  out.slot.reset();
  out.grabbed = camera->grab(out.frame);
  if (!out.grabbed) return;
  switch (kind) {
    case LookKind::Model: out.model = engine->confirmModel(out.frame, target); break;
    case LookKind::Region: out.region = engine->centerRegion(out.frame, target); break;
    case LookKind::Slot: out.slot = engine->selectSlot(out.frame, target, state); break;
  }
}

}  // namespace labseq::vision
