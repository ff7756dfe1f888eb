#include <doctest/doctest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "devices/vision/sim_camera.hpp"
#include "devices/vision/v4l2_camera.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq::vision;
using labseq::Result;

namespace {
bool same(const YuvFrame& a, const YuvFrame& b) {
  return cv::countNonZero(a.y != b.y) == 0 && cv::countNonZero(a.u != b.u) == 0 && cv::countNonZero(a.v != b.v) == 0;
}
}  // namespace

TEST_CASE("the simulated camera is deterministic for a seed") {
  const LabData& lab = test::defaultLab();
  SimCamera a(lab, *lab.device("fridge"), CameraModel{}, 42);
  SimCamera b(lab, *lab.device("fridge"), CameraModel{}, 42);
  SimCamera c(lab, *lab.device("fridge"), CameraModel{}, 43);
  YuvFrame fa, fb, fc;
  REQUIRE(a.grab(fa));
  REQUIRE(b.grab(fb));
  REQUIRE(c.grab(fc));
  REQUIRE(validate(fa));
  CHECK(fa.width() == 640);
  CHECK(fa.height() == 480);
  CHECK(same(fa, fb));
  CHECK_FALSE(same(fa, fc));
}

TEST_CASE("the simulated camera sees 10.5 x 8 cm at 14 cm and renders labels where the pinhole model puts them") {
  const CameraModel cam;
  CHECK(cam.width * cam.metresPerPixel() == doctest::Approx(0.105));
  CHECK(cam.height * cam.metresPerPixel() == doctest::Approx(0.079).epsilon(0.02));
  const LabData& lab = test::defaultLab();
  SimCamera sim(lab, *lab.device("centrifuge"), cam, 1);
  sim.setDisplacement({0.01, 0.0, 0.0});
  YuvFrame f;
  REQUIRE(sim.grab(f));
  // the first blue disc (-18, -6) mm on the plane, shifted by 10 mm: chroma at its centre is blue
  const double px = cam.cx + (-0.018 + 0.01) / cam.metresPerPixel();
  const double py = cam.cy + -0.006 / cam.metresPerPixel();
  const int u = f.u.at<std::uint8_t>(static_cast<int>(py / 2), static_cast<int>(px / 2)) - 128;
  const int v = f.v.at<std::uint8_t>(static_cast<int>(py / 2), static_cast<int>(px / 2)) - 128;
  const double angle = std::atan2(v, u) * 180.0 / std::numbers::pi;
  CHECK(std::hypot(u, v) > 45.0);
  CHECK(std::abs(angle - (347.0 - 360.0)) < 10.0);
}

TEST_CASE("illumination levels order the brightness and shrink the chroma signal") {
  const LabData& lab = test::defaultLab();
  const CameraModel cam;
  // chroma at the centre of cedex's green disc (-20, 4) mm
  const int cx = static_cast<int>((cam.cx - 0.020 / cam.metresPerPixel()) / 2);
  const int cy = static_cast<int>((cam.cy + 0.004 / cam.metresPerPixel()) / 2);
  std::vector<double> luma;
  std::vector<double> chroma;
  for (Illumination l : {Illumination::Overexposed, Illumination::Normal, Illumination::Dark, Illumination::VeryDark}) {
    SimCamera sim(lab, *lab.device("cedex"), cam, 3);
    sim.setIllumination(l);
    YuvFrame f;
    REQUIRE(sim.grab(f));
    luma.push_back(cv::mean(f.y)[0]);
    const cv::Rect block(cx - 3, cy - 3, 6, 6);
    chroma.push_back(std::hypot(cv::mean(f.u(block))[0] - 128.0, cv::mean(f.v(block))[0] - 128.0));
  }
  CHECK(luma[0] > luma[1]);
  CHECK(luma[1] > luma[2]);
  CHECK(luma[2] > luma[3]);
  CHECK(chroma[1] == doctest::Approx(60.0).epsilon(0.1));  // the label's saturation
  CHECK(chroma[0] < chroma[1]);                            // overexposure washes colors out
  CHECK(chroma[2] < chroma[0]);
  CHECK(chroma[3] < chroma[2]);
  CHECK(illuminationModel(Illumination::VeryDark).chroma / illuminationModel(Illumination::VeryDark).noiseC <
        illuminationModel(Illumination::Normal).chroma / illuminationModel(Illumination::Normal).noiseC / 5.0);
}

TEST_CASE("moving the simulated camera by the displacement cancels it") {
  const LabData& lab = test::defaultLab();
  SimCamera sim(lab, *lab.device("sampler"));
  sim.setDisplacement({0.012, -0.007, 0.1});
  const Eigen::Isometry3d d = planarIsometry(0.012, -0.007, 0.1);
  CHECK(sim.residual().isApprox(d, 1e-12));
  sim.moveCamera(d);
  CHECK(sim.residual().isApprox(Eigen::Isometry3d::Identity(), 1e-12));
}

TEST_CASE("displacements are expressed in the tool frame through the camera mounting") {
  CameraModel cam;
  const Eigen::Isometry3d inCamera = cam.toToolFrame(0.0, 100.0, 0.0);
  CHECK(inCamera.translation().x() == doctest::Approx(100.0 * cam.metresPerPixel()));
  cam.cameraToTool.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Isometry3d inTool = cam.toToolFrame(0.05, 100.0, 0.0);
  CHECK(inTool.translation().x() == doctest::Approx(0.0).epsilon(1e-9));
  CHECK(inTool.translation().y() == doctest::Approx(100.0 * cam.metresPerPixel()));
  CHECK(Eigen::AngleAxisd(inTool.linear()).angle() == doctest::Approx(0.05));
}

TEST_CASE("the V4L2 camera fails cleanly without a device") {
  V4l2Camera cam;
  YuvFrame f;
  const Result<> notOpen = cam.grab(f);
  CHECK_FALSE(notOpen);
  CHECK(notOpen.error().message.find("not open") != std::string::npos);
  const Result<> open = cam.open("/dev/video97");
  CHECK_FALSE(open);
  CHECK(open.error().message.find("/dev/video97") != std::string::npos);
  CHECK_FALSE(cam.isOpen());
  CHECK_FALSE(cam.grab(f));
}

TEST_CASE("a V4L2 camera that failed is opened again by the next grab") {
  // No capture device here: a path that appears between two grabs shows the grab opening it again
  // (it then fails one step further on, at the V4L2 query a plain file cannot answer).
  const auto dir = std::filesystem::temp_directory_path() / ("labseq_v4l2_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  struct Cleanup {
    std::filesystem::path dir;
    ~Cleanup() { std::filesystem::remove_all(dir); }
  } cleanup{dir};
  const std::string device = (dir / "video0").string();
  V4l2Camera cam;
  YuvFrame f;
  const Result<> first = cam.open(device);
  REQUIRE_FALSE(first);
  CHECK(first.error().message == "cannot open camera " + device + ": No such file or directory");
  std::ofstream(device) << "not a camera";
  const Result<> again = cam.grab(f);
  REQUIRE_FALSE(again);
  CHECK(again.error().message.find("camera " + device + ": not a V4L2 device") == 0);
  CHECK_FALSE(cam.isOpen());  // closed again: the next grab tries once more
}

TEST_CASE("a V4L2 camera's YUYV 4:2:2 lines become the engine's 4:2:0 frame: luma as is, chroma the mean of two rows") {
  // 4 x 4 pixels, 12 bytes per line (4 of them padding the device adds)
  const uint8_t yuyv[48] = {10, 100, 11, 200, 12, 50, 13, 60, 0xEE, 0xEE, 0xEE, 0xEE,
                            20, 101, 21, 203, 22, 70, 23, 90, 0xEE, 0xEE, 0xEE, 0xEE,
                            30, 0, 31, 0, 32, 255, 33, 255, 0xEE, 0xEE, 0xEE, 0xEE,
                            40, 1, 41, 2, 42, 255, 43, 254, 0xEE, 0xEE, 0xEE, 0xEE};
  YuvFrame f;
  REQUIRE(fromYuyv(yuyv, 4, 4, 12, f));
  REQUIRE(f.width() == 4);
  REQUIRE(f.height() == 4);
  CHECK(f.y.at<uint8_t>(3, 3) == 43);
  CHECK(f.u.at<uint8_t>(1, 0) == 1);    // (0 + 1 + 1) / 2
  CHECK(f.v.at<uint8_t>(1, 1) == 255);  // (255 + 254 + 1) / 2
  CHECK(f.y.at<uint8_t>(0, 0) == 10);
  CHECK(f.y.at<uint8_t>(0, 3) == 13);
  CHECK(f.y.at<uint8_t>(1, 1) == 21);
  CHECK(f.y.at<uint8_t>(1, 2) == 22);
  CHECK(f.u.at<uint8_t>(0, 0) == 101);  // (100 + 101 + 1) / 2
  CHECK(f.v.at<uint8_t>(0, 0) == 202);  // (200 + 203 + 1) / 2
  CHECK(f.u.at<uint8_t>(0, 1) == 60);
  CHECK(f.v.at<uint8_t>(0, 1) == 75);
  CHECK(validate(f));
  const Result<> odd = fromYuyv(yuyv, 3, 2, 12, f);
  CHECK_FALSE(odd);
  CHECK(odd.error().message.find("must be even") != std::string::npos);
  CHECK_FALSE(fromYuyv(yuyv, 4, 2, 6, f));  // a line shorter than 2 bytes per pixel
}
