#include "devices/lab/sim_tool_camera.hpp"

#include "devices/vision/sim_camera.hpp"

namespace labseq::lab {

namespace {
// A device this far off the optical axis shows none of its labels: the bench in view.
const vision::Displacement kNothingInView{0.3, 0.0, 0.0};
}  // namespace

SimToolCamera::SimToolCamera(std::vector<vision::SimCamera*> renderers, std::function<CameraScene()> scene)
    : renderers_(std::move(renderers)), scene_(std::move(scene)) {}

void SimToolCamera::expose() {
  const CameraScene s = scene_();
  const bool known = s.device >= 0 && static_cast<std::size_t>(s.device) < renderers_.size() && renderers_[s.device];
  shown_ = known ? renderers_[s.device] : nullptr;
  if (!shown_)  // no labels in view: any renderer shows the bench beside its device
    for (vision::SimCamera* r : renderers_)
      if (r) shown_ = r;
  if (!shown_) return;
  if (known && !s.covered)
    shown_->setResidual(s.residual);  // the whole true residual: height and tilt too
  else
    shown_->setDisplacement(kNothingInView);
}

Result<> SimToolCamera::grab(vision::YuvFrame& out) {
  if (!shown_) return Error{ErrorCode::Fault, "the simulated camera has no picture: no device of the lab has labels to render"};
  return shown_->grab(out);
}

}  // namespace labseq::lab
