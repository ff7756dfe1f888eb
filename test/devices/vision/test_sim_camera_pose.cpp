// The simulated camera renders the full 6-DOF residual: height changes the scale, tilt the perspective.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "devices/vision/center_model.hpp"
#include "devices/vision/regions.hpp"
#include "devices/vision/sim_camera.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq::vision;
using labseq::ActionStatus;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

YuvFrame grab(SimCamera& cam) {
  YuvFrame f;
  REQUIRE(cam.grab(f));
  return f;
}

bool same(const YuvFrame& a, const YuvFrame& b) {
  return cv::countNonZero(a.y != b.y) == 0 && cv::countNonZero(a.u != b.u) == 0 && cv::countNonZero(a.v != b.v) == 0;
}

// Mean distance of the regions' COGs from their centroid, in luma pixels: the image scale of the labels.
double spread(const YuvFrame& f) {
  const ColorSet colors = test::defaultColors();  // the finder keeps a reference
  RegionFinder finder(colors);
  std::vector<Region> regions;
  REQUIRE(finder.find(f, regions));
  REQUIRE(regions.size() >= 4);
  double cx = 0.0;
  double cy = 0.0;
  for (const Region& r : regions) {
    cx += r.x / static_cast<double>(regions.size());
    cy += r.y / static_cast<double>(regions.size());
  }
  double s = 0.0;
  for (const Region& r : regions) {
    s += std::hypot(r.x - cx, r.y - cy) / static_cast<double>(regions.size());
  }
  return s;
}

struct Centred {
  ActionStatus status;
  std::string message;
  ViewOffset left;
};

Centred centre(SimCamera& cam, const std::string& device) {
  VisionEngine engine(test::defaultColors());
  REQUIRE(engine.loadModels(test::kModelDir));
  CenterModelAction action;
  REQUIRE(action.start(engine, device, [&cam](YuvFrame& f) { return cam.grab(f); }));
  ActionStatus st = action.step(0.0);
  while (st == ActionStatus::Running) {
    cam.moveCamera(action.correction());
    st = action.step(0.0);
  }
  return {st, action.message(), cam.viewOffset()};
}

}  // namespace

TEST_CASE("a 6-DOF residual round-trips, and moving the camera by it cancels it") {
  const LabData& lab = test::defaultLab();
  SimCamera cam(lab, *lab.device("pipette"));
  Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
  r.linear() = (Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitX())).toRotationMatrix();
  r.translation() = Eigen::Vector3d(0.004, -0.003, -0.002);
  cam.setResidual(r);
  CHECK(cam.residual().isApprox(r, 1e-12));
  CHECK(cam.viewOffset().tilt == doctest::Approx(0.02).epsilon(1e-3));
  cam.moveCamera(r);
  CHECK(cam.residual().isApprox(Eigen::Isometry3d::Identity(), 1e-12));
  const ViewOffset v = cam.viewOffset();
  CHECK(std::abs(v.x) + std::abs(v.y) + std::abs(v.height) < 1e-12);
  CHECK(std::abs(v.theta) + std::abs(v.tilt) < 1e-6);  // acos near 1 loses half the digits
}

TEST_CASE("a displacement and its residual pose render the same image; the lab's raised residual is a height") {
  const LabData& lab = test::defaultLab();
  const Displacement d{0.003, 0.002, 2.0 * kDeg, 1.0 * kDeg, -0.5 * kDeg, 0.002};
  SimCamera a(lab, *lab.device("scanner"), CameraModel{}, 9);
  SimCamera b(lab, *lab.device("scanner"), CameraModel{}, 9);
  a.setDisplacement(d);
  b.setResidual(residualPose(d, CameraModel{}.viewingHeight));
  CHECK(same(grab(a), grab(b)));
  // lab::SimRobot's residual of a device raised by 3 mm: its frame (z into the device) moved by -3 mm
  SimCamera c(lab, *lab.device("scanner"));
  c.setResidual(Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, -0.003)));
  CHECK(c.viewOffset().height == doctest::Approx(0.003));
}

TEST_CASE("a raised device renders larger, a lowered one smaller, by the ratio of the distances") {
  const LabData& lab = test::defaultLab();
  const DeviceLayout& dev = *lab.device("storage");  // all labels in the device plane
  const double h = CameraModel{}.viewingHeight;
  SimCamera cam(lab, dev, CameraModel{}, 3);
  const double taught = spread(grab(cam));
  cam.setDisplacement({0.0, 0.0, 0.0, 0.0, 0.0, 0.006});
  const double raised = spread(grab(cam));
  cam.setDisplacement({0.0, 0.0, 0.0, 0.0, 0.0, -0.006});
  const double lowered = spread(grab(cam));
  CHECK(raised / taught == doctest::Approx(h / (h - 0.006)).epsilon(0.005));
  CHECK(lowered / taught == doctest::Approx(h / (h + 0.006)).epsilon(0.005));
}

TEST_CASE("a tilted device renders in perspective: the side tilted towards the camera is larger") {
  const LabData& lab = test::defaultLab();
  SimCamera cam(lab, *lab.device("storage"), CameraModel{}, 3);
  const YuvFrame flat = grab(cam);
  cam.setDisplacement({0.0, 0.0, 0.0, 0.0, 4.0 * kDeg});  // about the device's y axis
  const YuvFrame tilted = grab(cam);
  CHECK_FALSE(same(flat, tilted));
  const ColorSet colors = test::defaultColors();
  RegionFinder finder(colors);
  std::vector<Region> a;
  std::vector<Region> b;
  REQUIRE(finder.find(flat, a));
  REQUIRE(finder.find(tilted, b));
  const auto areaOf = [](const std::vector<Region>& rs, bool right) {
    double s = 0.0;
    for (const Region& r : rs) {
      s += (r.x > 320.0) == right ? r.area : 0.0;
    }
    return s;
  };
  // +y tilt turns the device's +x side towards the camera (device z points away from it)
  const double rightGrowth = areaOf(b, true) / areaOf(a, true);
  const double leftGrowth = areaOf(b, false) / areaOf(a, false);
  CHECK(rightGrowth > leftGrowth * 1.02);
}

TEST_CASE("centermodel converges on a tilted or slightly raised device and fails clearly on a much raised one") {
  const LabData& lab = test::defaultLab();
  for (const Displacement& d : {Displacement{0.008, -0.006, 4.0 * kDeg, 2.0 * kDeg, -2.0 * kDeg, 0.0},
                                Displacement{-0.010, 0.005, -3.0 * kDeg, 0.0, 0.0, 0.002}}) {
    CAPTURE(d.z);
    SimCamera cam(lab, *lab.device("fridge"), CameraModel{}, 12);
    cam.setDisplacement(d);
    const Centred c = centre(cam, "fridge");
    REQUIRE_MESSAGE(c.status == ActionStatus::Succeeded, c.message);
    CHECK(std::hypot(c.left.x, c.left.y) < 0.3e-3);
    CHECK(std::abs(c.left.theta) < 0.2 * kDeg);
    // what a planar correction cannot remove stays: R = Ry Rx, so cos(tilt) = cos(tiltX) cos(tiltY)
    CHECK(c.left.tilt == doctest::Approx(std::acos(std::cos(d.tiltX) * std::cos(d.tiltY))).epsilon(1e-6));
    CHECK(c.left.height == doctest::Approx(d.z).epsilon(1e-6));
  }
  SimCamera cam(lab, *lab.device("fridge"), CameraModel{}, 12);
  cam.setDisplacement({0.004, 0.0, 0.0, 0.0, 0.0, 0.015});  // 15 mm nearer: 12 % larger than taught
  const Centred c = centre(cam, "fridge");
  CHECK(c.status == ActionStatus::Failed);
  CHECK(c.message.find("LSE") != std::string::npos);
  CHECK(c.message.find("above the limit") != std::string::npos);
}
