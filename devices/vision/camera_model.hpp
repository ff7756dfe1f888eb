// Pinhole camera looking straight down at the device plane from a known viewing height.
#pragma once

#include <Eigen/Geometry>

namespace labseq::vision {

// Default: 640x480 wide-angle lens that sees about 10.5 x 8 cm at 14 cm (square pixels).
struct CameraModel {
  int width = 640;
  int height = 480;
  double focal = 640.0 * 0.14 / 0.105;  // pixels
  double cx = 319.5;                    // principal point, luma pixel coordinates
  double cy = 239.5;
  double viewingHeight = 0.14;          // metres from the optical centre to the labelled plane
  // Camera frame (x right, y down in the image, z along the optical axis) in the tool frame.
  Eigen::Isometry3d cameraToTool = Eigen::Isometry3d::Identity();

  double metresPerPixel() const { return viewingHeight / focal; }
  // A pixel's point on the labelled plane, in the camera frame (x, y; z = viewingHeight).
  Eigen::Vector2d pixelToPlane(double x, double y) const {
    return {(x - cx) * metresPerPixel(), (y - cy) * metresPerPixel()};
  }
  // A planar image displacement (rotation theta about the principal point, translation in pixels)
  // as a metric displacement in the tool frame.
  Eigen::Isometry3d toToolFrame(double theta, double txPixels, double tyPixels) const {
    Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
    d.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    d.translation() = Eigen::Vector3d(txPixels * metresPerPixel(), tyPixels * metresPerPixel(), 0.0);
    return cameraToTool * d * cameraToTool.inverse();
  }
};

}  // namespace labseq::vision
