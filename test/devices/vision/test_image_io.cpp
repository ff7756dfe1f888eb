#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "devices/vision/engine.hpp"
#include "devices/vision/image_io.hpp"
#include "devices/vision/png_file.hpp"
#include "devices/vision/sim_camera.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq::vision;
using labseq::Result;

TEST_CASE("an image file round trip keeps the scene recognisable (teach/vision from files)") {
  const LabData& lab = test::defaultLab();
  SimCamera cam(lab, *lab.device("scanner"));
  cam.setDisplacement({-0.004, 0.006, -0.05});
  YuvFrame f;
  REQUIRE(cam.grab(f));
  const std::string path = (std::filesystem::temp_directory_path() / "labseq_vision_scanner.png").string();
  REQUIRE(saveImage(f, path));
  Result<YuvFrame> back = loadImage(path);
  REQUIRE_MESSAGE(back, back.error().message);
  CHECK(validate(*back));
  VisionEngine engine(test::defaultColors());
  REQUIRE(engine.loadModels(test::kModelDir));
  Result<Confirmation> a = engine.confirmModel(f, "scanner");
  Result<Confirmation> b = engine.confirmModel(*back, "scanner");
  REQUIRE(a);
  REQUIRE_MESSAGE(b, b.error().message);
  CHECK((a->displacement.translation() - b->displacement.translation()).norm() < 0.1e-3);
}

TEST_CASE("missing or corrupt image files are refused") {
  CHECK_FALSE(loadImage("/nonexistent/image.png"));
  const std::string path = (std::filesystem::temp_directory_path() / "labseq_vision_corrupt.png").string();
  std::ofstream(path) << "not a png";
  const Result<YuvFrame> r = loadImage(path);
  REQUIRE_FALSE(r);
  CHECK(r.error().message.find(path) != std::string::npos);
  CHECK_FALSE(saveImage(YuvFrame{}, path));
}

TEST_CASE("PNG files: gray and BGR round trips, and what is refused") {
  const std::string dir = std::filesystem::temp_directory_path().string();
  cv::Mat gray(3, 5, CV_8UC1);
  for (int i = 0; i < gray.rows * gray.cols; ++i) gray.data[i] = static_cast<uchar>(i * 17);
  REQUIRE(writePng(dir + "/labseq_png_gray.png", gray));
  Result<cv::Mat> back = readPngBgr(dir + "/labseq_png_gray.png");
  REQUIRE_MESSAGE(back, back.error().message);
  REQUIRE(back->type() == CV_8UC3);
  REQUIRE(back->size() == gray.size());
  for (int r = 0; r < gray.rows; ++r)
    for (int c = 0; c < gray.cols; ++c) CHECK(back->at<cv::Vec3b>(r, c) == cv::Vec3b(gray.at<uchar>(r, c), gray.at<uchar>(r, c), gray.at<uchar>(r, c)));

  cv::Mat bgr(2, 2, CV_8UC3, cv::Scalar(10, 20, 30));  // blue 10, green 20, red 30
  REQUIRE(writePng(dir + "/labseq_png_bgr.png", bgr));
  Result<cv::Mat> again = readPngBgr(dir + "/labseq_png_bgr.png");
  REQUIRE(again);
  CHECK(again->at<cv::Vec3b>(1, 1) == cv::Vec3b(10, 20, 30));

  const Result<> floats = writePng(dir + "/labseq_png_float.png", cv::Mat(2, 2, CV_32FC1));
  REQUIRE_FALSE(floats);
  CHECK(floats.error().message.find("only 8-bit gray or BGR") != std::string::npos);
  const Result<> nowhere = writePng("/nonexistent/dir/x.png", gray);
  REQUIRE_FALSE(nowhere);
  CHECK(nowhere.error().message.find("/nonexistent/dir/x.png") != std::string::npos);
}
