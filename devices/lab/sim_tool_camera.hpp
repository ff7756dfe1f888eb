#pragma once
// The simulated lab's camera at the tool, behind vision::Camera: the robot's side grabs frames and
// runs its vision engine on them, and only this camera knows which device is in view and where it
// truly is. At expose() (the loop thread, when a look is handed over) it asks the lab what is in
// view and poses that device's renderer; grab() (the vision worker) renders it.
#include <functional>
#include <vector>

#include <Eigen/Geometry>

#include "devices/vision/camera.hpp"

namespace labseq::vision {
class SimCamera;
}

namespace labseq::lab {

// What the camera sees at a moment: the simulation's truth.
struct CameraScene {
  int device = -1;  // the device whose labels are in view (-1: none)
  Eigen::Isometry3d residual = Eigen::Isometry3d::Identity();  // its taught camera pose in the camera's frame
  bool covered = false;  // its labels are covered (the dry run's fault ModelNotFound)
};

class SimToolCamera final : public vision::Camera {
 public:
  // renderers: per device index, the simulated camera that renders its labels (null: none);
  // scene: what is in view now, asked at every expose().
  SimToolCamera(std::vector<vision::SimCamera*> renderers, std::function<CameraScene()> scene);

  void expose() override;
  Result<> grab(vision::YuvFrame& out) override;

 private:
  std::vector<vision::SimCamera*> renderers_;
  std::function<CameraScene()> scene_;
  vision::SimCamera* shown_ = nullptr;  // the renderer of the last exposure
};

}  // namespace labseq::lab
