#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "camera/engine.hpp"
#include "camera/image_io.hpp"
#include "camera/sim_camera.hpp"
#include "support.hpp"

using namespace labseq::vision;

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
