// The robot's looks (devices/robot/looks.hpp): a look through any vision::Camera, handed to the
// worker and collected by poll; the camera's picture is taken when the look is handed over; one
// look at a time; the engine's refusal names the device; snapshots when a folder is given.
#include <doctest/doctest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <numbers>
#include <string>
#include <thread>

#include "devices/robot/looks.hpp"
#include "devices/vision/engine.hpp"
#include "devices/vision/sim_camera.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq;
using labseq::vision::test::defaultColors;
using labseq::vision::test::defaultLab;
using labseq::vision::test::kModelDir;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A camera that counts its exposures and delivers what its renderer shows at that moment.
struct CountingCamera final : vision::Camera {
  vision::SimCamera& renderer;
  int exposures = 0;
  explicit CountingCamera(vision::SimCamera& r) : renderer(r) {}
  void expose() override { ++exposures; }
  Result<> grab(vision::YuvFrame& out) override { return renderer.grab(out); }
};

// A camera whose frame waits until the test lets it go: a look stays in flight as long as needed.
struct GatedCamera final : vision::Camera {
  vision::SimCamera& renderer;
  std::atomic<bool> open{false};
  explicit GatedCamera(vision::SimCamera& r) : renderer(r) {}
  Result<> grab(vision::YuvFrame& out) override {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!open.load() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::microseconds(100));
    return renderer.grab(out);
  }
};

ActionStatus collect(robot::Looks& looks, vm::ErrorText& err) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  ActionStatus s = looks.poll(1.5, err);
  while (s == ActionStatus::Running && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    s = looks.poll(1.5, err);
  }
  return s;
}

struct Bench {
  vision::VisionEngine engine{defaultColors()};
  vision::SimCamera renderer{defaultLab(), *defaultLab().device("pipette"), vision::CameraModel{}, 5};
  CountingCamera camera{renderer};
  Bench() { REQUIRE(engine.loadModels(kModelDir)); }
};

}  // namespace

TEST_CASE("a model look answers the displacement the camera shows, once collected") {
  Bench b;
  robot::Looks looks(b.engine, b.camera, "");
  CHECK(looks.knowsModel("pipette"));
  CHECK_FALSE(looks.knowsModel("toaster"));
  b.renderer.setDisplacement({0.003, -0.002, 2.0 * kDeg});
  builtins::Displacement out;
  vm::ErrorText err;
  REQUIRE(looks.beginModel("pipette", "pipette", out, err) == ActionStatus::Running);
  CHECK(b.camera.exposures == 1);
  REQUIRE_MESSAGE(collect(looks, err) == ActionStatus::Succeeded, err.view());
  CHECK(out.lse > 0);
  CHECK(out.lse < 3.0);
  CHECK(out.pose.translation().head<2>().norm() > 0.002);  // it saw the device off the axis
  CHECK(looks.snapshots().empty());                       // no folder: no pictures
}

TEST_CASE("one look at a time; no answer without a look; the refusal of the engine names the device") {
  Bench b;
  GatedCamera gated(b.renderer);
  robot::Looks looks(b.engine, gated, "");
  builtins::Displacement out;
  vm::ErrorText err;
  CHECK(looks.poll(0, err) == ActionStatus::Failed);  // nothing asked: nothing to read
  CHECK(std::string(err.view()) == "vision: no look in flight");
  REQUIRE(looks.beginModel("pipette", "pipette", out, err) == ActionStatus::Running);
  vm::ErrorText busy;
  CHECK(looks.beginModel("pipette", "pipette", out, busy) == ActionStatus::Failed);  // the first is held at the camera
  CHECK(std::string(busy.view()).find("still busy") != std::string::npos);
  CHECK(looks.poll(0, err) == ActionStatus::Running);
  gated.open = true;
  REQUIRE(collect(looks, err) == ActionStatus::Succeeded);

  // a cancelled look gives no answer, not an earlier one
  gated.open = false;
  REQUIRE(looks.beginModel("pipette", "pipette", out, err) == ActionStatus::Running);
  looks.cancel();
  gated.open = true;
  looks.wait();
  CHECK(looks.poll(0, err) == ActionStatus::Failed);

  robot::Looks direct(b.engine, b.camera, "");

  b.renderer.setDisplacement({0.3, 0, 0});  // nothing of the pipette in view
  REQUIRE(direct.beginModel("pipette", "pipette", out, err) == ActionStatus::Running);
  CHECK(collect(direct, err) == ActionStatus::Failed);
  CHECK(std::string(err.view()).rfind("device pipette: ", 0) == 0);
}

TEST_CASE("with a snapshot folder every look is kept as a picture with what the engine found") {
  Bench b;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("labseq_test_looks_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  robot::Looks looks(b.engine, b.camera, dir.string());
  builtins::Displacement out;
  vm::ErrorText err;
  REQUIRE(looks.beginModel("pipette", "pipette", out, err) == ActionStatus::Running);
  REQUIRE(collect(looks, err) == ActionStatus::Succeeded);
  REQUIRE(looks.snapshots().size() == 1);
  const robot::Snapshot& s = looks.snapshots()[0];
  CHECK(s.what == "model");
  CHECK(s.ok);
  CHECK(s.time == 1.5);
  CHECK(s.result.rfind("LSE ", 0) == 0);
  CHECK_FALSE(s.regions.empty());
  CHECK_FALSE(s.modelPoints.empty());
  CHECK(std::filesystem::exists(s.file));
  std::filesystem::remove_all(dir);
}
