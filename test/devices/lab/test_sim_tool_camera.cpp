// The simulated camera at the tool (devices/lab/sim_tool_camera.hpp): the picture shows the scene
// as it was at expose(), the device in view with its true residual, the bench when nothing (or
// only covered labels) is in view.
#include <doctest/doctest.h>

#include <string>

#include "devices/lab/sim_tool_camera.hpp"
#include "devices/vision/engine.hpp"
#include "devices/vision/sim_camera.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq;
using labseq::vision::test::defaultColors;
using labseq::vision::test::defaultLab;
using labseq::vision::test::kModelDir;

namespace {

struct Rig {
  vision::VisionEngine engine{defaultColors()};
  vision::SimCamera pipette{defaultLab(), *defaultLab().device("pipette"), vision::CameraModel{}, 3};
  vision::SimCamera centrifuge{defaultLab(), *defaultLab().device("centrifuge"), vision::CameraModel{}, 4};
  lab::CameraScene scene;
  lab::SimToolCamera camera{{&pipette, nullptr, &centrifuge}, [this] { return scene; }};
  Rig() { REQUIRE(engine.loadModels(kModelDir)); }

  // Exposes (unless told not to), grabs, and asks the engine whether it sees the model.
  bool sees(const char* model, bool expose = true) {
    if (expose) camera.expose();
    vision::YuvFrame f;
    REQUIRE(camera.grab(f));
    return engine.confirmModel(f, model).ok();
  }
};

}  // namespace

TEST_CASE("the device in view is rendered; the picture is the scene at expose()") {
  Rig r;
  r.scene.device = 0;
  CHECK(r.sees("pipette"));
  CHECK_FALSE(r.sees("centrifuge", false));
  r.scene.device = 2;  // the arm turned to the centrifuge, but no picture was taken since
  CHECK(r.sees("pipette", false));
  CHECK(r.sees("centrifuge"));
  CHECK_FALSE(r.sees("pipette", false));
}

TEST_CASE("nothing in view, a device without labels, or covered labels: the bench, no model") {
  Rig r;
  r.scene.device = -1;
  CHECK_FALSE(r.sees("pipette"));
  CHECK_FALSE(r.sees("centrifuge", false));
  r.scene.device = 1;  // a device with no renderer (no labels)
  CHECK_FALSE(r.sees("pipette"));
  CHECK_FALSE(r.sees("centrifuge", false));
  r.scene.device = 2;
  r.scene.covered = true;
  CHECK_FALSE(r.sees("centrifuge"));
  r.scene.covered = false;
  CHECK(r.sees("centrifuge"));
}

TEST_CASE("a lab without labels to render: the camera says it has no picture") {
  lab::SimToolCamera camera{{nullptr}, [] { return lab::CameraScene{}; }};
  camera.expose();
  vision::YuvFrame f;
  auto grabbed = camera.grab(f);
  REQUIRE_FALSE(grabbed);
  CHECK(grabbed.error().message.find("no picture") != std::string::npos);
}
