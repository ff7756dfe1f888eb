// Simulated camera: renders a device's colored labels at a displacement, with noise and illumination.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "devices/vision/camera.hpp"
#include "devices/vision/camera_model.hpp"
#include "devices/vision/lab_data.hpp"

namespace labseq::vision {

// The four conditions of the paper's Fig. 11.
enum class Illumination { Overexposed, Normal, Dark, VeryDark };
const char* toString(Illumination light);

// Luma Y' = gain*Y + offset, chroma C' = chroma*C; Gaussian noise; everything clipped to 0..255.
struct IlluminationModel {
  double gain;
  double offset;
  double chroma;
  double noiseY;  // standard deviation, luma units
  double noiseC;  // standard deviation at chroma resolution, U/V units
};
IlluminationModel illuminationModel(Illumination light);

// Where the device is relative to where it was when its model was taught (metres, radians).
struct Displacement {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;  // about the optical axis
  double tiltX = 0.0;  // tilts of the device plane about its own x and y axes: perspective
  double tiltY = 0.0;  // the 2-d model does not explain
  double z = 0.0;      // raised towards the camera: a larger image scale the 2-d model does not explain
};
Eigen::Isometry3d planarIsometry(double x, double y, double theta);
// The full 6-DOF residual of a displacement: the taught camera pose seen from the camera at its
// nominal pose (identity when the device is where it was taught).
Eigen::Isometry3d residualPose(const Displacement& d, double viewingHeight);

// The device as the camera sees it now: the in-plane part a planar correction removes (the device
// origin off the optical axis, the rotation about it) and the out-of-plane part it cannot.
struct ViewOffset {
  double x = 0.0;       // metres, camera frame
  double y = 0.0;
  double theta = 0.0;   // radians, about the optical axis
  double height = 0.0;  // metres the device is nearer the camera than the viewing height
  double tilt = 0.0;    // radians between the device's normal and the optical axis
};

class SimCamera : public Camera {
 public:
  SimCamera(const LabData& lab, const DeviceLayout& device, CameraModel camera = {}, std::uint64_t seed = 1);

  // Places the device at this displacement from its taught pose and the camera at its nominal pose.
  void setDisplacement(const Displacement& d);
  // The same from a full 6-DOF residual (the taught camera pose in the current camera frame, as
  // the lab's world knows it): height changes the scale, tilt the perspective.
  void setResidual(const Eigen::Isometry3d& residual);
  void setIllumination(Illumination light) { light_ = light; }
  void setSlotFull(std::size_t slot, bool full);
  // Moves the camera by a correction expressed in the current camera frame, as the arm would.
  void moveCamera(const Eigen::Isometry3d& correction);
  // The full 6-DOF residual still seen (identity once the camera is back at the taught pose).
  Eigen::Isometry3d residual() const;
  // The residual split into what centring can remove and what it cannot (the truth of accuracy tests).
  ViewOffset viewOffset() const;

  Result<> grab(YuvFrame& out) override;

 private:
  struct Shape {
    LabelShape::Kind kind;
    double x, y, z, r, halfW, halfL, cosA, sinA;
    float yv, u, v;
  };
  void buildShapes();

  const DeviceLayout& device_;
  const LabData& lab_;
  CameraModel camera_;
  Illumination light_ = Illumination::Normal;
  cv::RNG rng_;
  Eigen::Isometry3d nominal_;     // device frame in the camera frame at the taught pose
  Eigen::Isometry3d devicePose_;  // device frame (z into the device) in the nominal camera frame (world)
  Eigen::Isometry3d cameraPose_ = Eigen::Isometry3d::Identity();
  std::vector<bool> full_;
  std::vector<Shape> shapes_;  // sorted by height, highest (nearest the camera) first; z = -height
};

}  // namespace labseq::vision
