#include <doctest/doctest.h>

#include <filesystem>

#include "devices/vision/debug_pictures.hpp"
#include "devices/vision/sim_camera.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq::vision;
using labseq::Result;

TEST_CASE("debug pictures are written and non-empty") {
  VisionEngine engine(test::defaultColors());
  REQUIRE(engine.loadModels(test::kModelDir));
  const LabData& lab = test::defaultLab();
  SimCamera cam(lab, *lab.device("centrifuge"));
  cam.setDisplacement({0.006, 0.004, 0.1});
  cam.setIllumination(Illumination::Dark);
  YuvFrame f;
  REQUIRE(cam.grab(f));
  const std::string dir = (std::filesystem::temp_directory_path() / "labseq_vision_debug").string();
  std::filesystem::remove_all(dir);
  Result<std::vector<std::string>> paths = writeDebugPictures(engine, f, dir, "centrifuge");
  REQUIRE_MESSAGE(paths, paths.error().message);
  CHECK(paths->size() == static_cast<std::size_t>(engine.colors().size()) + 3);
  for (const std::string& p : *paths) {
    CAPTURE(p);
    CHECK(std::filesystem::file_size(p) > 1000);
  }
  CHECK(std::filesystem::exists(dir + "/centrifuge_match.png"));
  CHECK(std::filesystem::exists(dir + "/centrifuge_sim_blue.png"));
  CHECK_FALSE(writeDebugPictures(engine, YuvFrame{}, dir, "bad"));
}
