#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "devices/vision/center_model.hpp"
#include "devices/vision/engine.hpp"
#include "devices/vision/sim_camera.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq::vision;
using labseq::ActionStatus;
using labseq::Error;
using labseq::ErrorCode;
using labseq::Result;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Fixture {
  VisionEngine engine{test::defaultColors()};
  Fixture() { REQUIRE(engine.loadModels(test::kModelDir)); }
};

YuvFrame image(const DeviceLayout& d, Displacement disp, Illumination light = Illumination::Normal,
               std::uint64_t seed = 5) {
  SimCamera cam(test::defaultLab(), d, CameraModel{}, seed);
  cam.setIllumination(light);
  cam.setDisplacement(disp);
  YuvFrame f;
  REQUIRE(cam.grab(f));
  return f;
}

double rotZ(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

}  // namespace

TEST_CASE("confirmmodel names the device and recovers its displacement from one image") {
  Fixture fx;
  const LabData& lab = test::defaultLab();
  const YuvFrame f = image(*lab.device("pipette"), {0.005, -0.003, 4.0 * kDeg});
  Result<Confirmation> c = fx.engine.confirmModel(f, "pipette");
  REQUIRE_MESSAGE(c, c.error().message);
  CHECK(c->displacement.translation().x() == doctest::Approx(0.005).epsilon(0.1));
  CHECK(c->displacement.translation().y() == doctest::Approx(-0.003).epsilon(0.1));
  CHECK(std::abs(rotZ(c->displacement) - 4.0 * kDeg) < 0.3 * kDeg);
  CHECK(c->lse < fx.engine.params().match.lseLimit);
  CHECK(c->runnerUpLse > 2.0 * c->lse);

  Result<Confirmation> wrong = fx.engine.confirmModel(f, "fridge");
  REQUIRE_FALSE(wrong);
  CHECK(wrong.error().message.find("fridge") != std::string::npos);
  CHECK_FALSE(fx.engine.confirmModel(f, "nosuchdevice"));
}

TEST_CASE("a scene that matches no model is rejected with the LSE seen and the limit") {
  Fixture fx;
  LabData lab = test::defaultLab();
  DeviceLayout scrambled = *lab.device("centrifuge");  // same colors, different geometry
  scrambled.name = "scrambled";
  scrambled.labels[0].x = 0.012;
  scrambled.labels[0].y = -0.008;
  scrambled.labels[3].x = -0.015;
  lab.devices.push_back(scrambled);
  SimCamera cam(lab, lab.devices.back());
  YuvFrame f;
  REQUIRE(cam.grab(f));
  Result<Confirmation> c = fx.engine.confirmModel(f, "centrifuge");
  REQUIRE_FALSE(c);
  CHECK(c.error().message.find("LSE") != std::string::npos);
  CHECK(c.error().message.find("limit") != std::string::npos);
}

TEST_CASE("a color missing from the scene is reported, not guessed around") {
  Fixture fx;
  LabData lab = test::defaultLab();
  DeviceLayout partial = *lab.device("centrifuge");
  partial.name = "partial";
  partial.labels.pop_back();  // the red label
  lab.devices.push_back(partial);
  SimCamera cam(lab, lab.devices.back());
  YuvFrame f;
  REQUIRE(cam.grab(f));
  Result<Confirmation> c = fx.engine.confirmModel(f, "centrifuge");
  REQUIRE_FALSE(c);
  CHECK(c.error().message.find("red") != std::string::npos);
  CHECK_FALSE(fx.engine.confirmModel(YuvFrame{}, "centrifuge"));
}

TEST_CASE("two devices that fit equally well are ambiguous") {
  Fixture fx;
  Result<Model> twin = loadModel(test::kModelDir + "/centrifuge.model");
  REQUIRE(twin);
  twin->device = "centrifuge_twin";
  REQUIRE(fx.engine.addModel(*twin));
  const YuvFrame f = image(*test::defaultLab().device("centrifuge"), {});
  Result<Confirmation> c = fx.engine.confirmModel(f, "centrifuge");
  REQUIRE_FALSE(c);
  CHECK(c.error().message.find("ambiguous") != std::string::npos);
}

TEST_CASE("centerregion returns the offset of the region nearest the image centre") {
  Fixture fx;
  const YuvFrame f = image(*test::defaultLab().device("centrifuge"), {});
  Result<Eigen::Isometry3d> d = fx.engine.centerRegion(f, "red");
  REQUIRE(d);
  // red disc at (-4, -2) mm, 5 mm above the plane: seen at 135 mm, converted at the 140 mm viewing height
  CHECK(std::abs(d->translation().x() - -0.004 * 140.0 / 135.0) < 0.04e-3);
  CHECK(std::abs(d->translation().y() - -0.002 * 140.0 / 135.0) < 0.04e-3);
  Result<Eigen::Isometry3d> blue = fx.engine.centerRegion(f, "blue");  // two blue discs: (6, 7) is nearer
  REQUIRE(blue);
  CHECK(blue->translation().x() == doctest::Approx(0.006).epsilon(0.03));
  CHECK_FALSE(fx.engine.centerRegion(f, "green"));
  CHECK_FALSE(fx.engine.centerRegion(f, "purple"));
}

TEST_CASE("selectslot finds free and full rack positions") {
  Fixture fx;
  const LabData& lab = test::defaultLab();
  SimCamera cam(lab, *lab.device("storage"));
  cam.setDisplacement({0.004, 0.002, 3.0 * kDeg});
  cam.setSlotFull(0, true);
  cam.setSlotFull(1, true);
  YuvFrame f;
  REQUIRE(cam.grab(f));
  Result<SlotSelection> freeSlot = fx.engine.selectSlot(f, "storage", SlotState::Free);
  REQUIRE_MESSAGE(freeSlot, freeSlot.error().message);
  CHECK(freeSlot->slot == 2);
  // slot 2 sits at (10, -3.5) mm on the rack; the rack is displaced by (4, 2) mm and 3 deg
  const Eigen::Vector3d expect = planarIsometry(0.004, 0.002, 3.0 * kDeg) * Eigen::Vector3d(0.010, -0.0035, 0.0);
  CHECK((freeSlot->pose.translation() - expect).norm() < 0.3e-3);
  Result<SlotSelection> full = fx.engine.selectSlot(f, "storage", SlotState::Full);
  REQUIRE_MESSAGE(full, full.error().message);
  CHECK(full->slot == 0);

  for (std::size_t i = 0; i < 6; ++i) {
    cam.setSlotFull(i, true);
  }
  REQUIRE(cam.grab(f));
  Result<SlotSelection> none = fx.engine.selectSlot(f, "storage", SlotState::Free);
  REQUIRE_FALSE(none);
  CHECK(none.error().message.find("6 in the other state") != std::string::npos);
  CHECK_FALSE(fx.engine.selectSlot(f, "centrifuge", SlotState::Free));  // no slots
}

TEST_CASE("centermodel iterates image, correction, arm move until within tolerance") {
  Fixture fx;
  const LabData& lab = test::defaultLab();
  SimCamera cam(lab, *lab.device("centrifuge"));
  cam.setDisplacement({0.015, -0.012, -8.0 * kDeg});
  CenterModelAction action;
  REQUIRE(action.start(fx.engine, "centrifuge", [&cam](YuvFrame& f) { return cam.grab(f); }));
  ActionStatus st = action.step(0.0);
  CHECK(st == ActionStatus::Running);
  CHECK(action.correction().translation().norm() > 0.01);
  while (st == ActionStatus::Running) {
    cam.moveCamera(action.correction());
    st = action.step(0.0);
  }
  REQUIRE_MESSAGE(st == ActionStatus::Succeeded, action.message());
  CHECK(action.tries() >= 2);
  CHECK(cam.residual().translation().norm() < 0.3e-3);
  CHECK((action.total().translation() - Eigen::Vector3d(0.015, -0.012, 0.0)).norm() < 0.5e-3);
}

TEST_CASE("centermodel refuses bad starts and fails with the remaining displacement") {
  Fixture fx;
  const LabData& lab = test::defaultLab();
  SimCamera cam(lab, *lab.device("centrifuge"));
  CenterModelAction action;
  CHECK_FALSE(action.start(fx.engine, "nosuch", [&cam](YuvFrame& f) { return cam.grab(f); }));
  CHECK_FALSE(action.start(fx.engine, "centrifuge", nullptr));
  CHECK_FALSE(action.start(fx.engine, "centrifuge", [&cam](YuvFrame& f) { return cam.grab(f); }, {0.0, 0.001, 3}));
  CHECK(action.step(0.0) == ActionStatus::Failed);  // not started

  cam.setDisplacement({0.01, 0.0, 0.0});
  REQUIRE(action.start(fx.engine, "centrifuge", [&cam](YuvFrame& f) { return cam.grab(f); },
                       CenterOptions{0.2e-3, 0.1 * kDeg, 1}));
  CHECK(action.step(0.0) == ActionStatus::Failed);
  // 10 mm minus the parallax of the raised labels, which the 2-d model averages
  CHECK((action.message().find("remaining 9.") != std::string::npos ||
         action.message().find("remaining 10.") != std::string::npos));
  CHECK(action.message().find("LSE") != std::string::npos);

  cam.setDisplacement({0.01, 0.0, 0.0});
  REQUIRE(action.start(fx.engine, "centrifuge", [&cam](YuvFrame& f) { return cam.grab(f); }));
  CHECK(action.step(0.0) == ActionStatus::Running);
  action.halt();
  CHECK(action.correction().isApprox(Eigen::Isometry3d::Identity()));  // nothing more to move
  CHECK(action.step(0.0) == ActionStatus::Failed);
  CHECK(action.message().find("halted") != std::string::npos);

  REQUIRE(action.start(fx.engine, "centrifuge", [](YuvFrame&) { return Result<>(Error{ErrorCode::Io, "no device"}); }));
  CHECK(action.step(0.0) == ActionStatus::Failed);
  CHECK(action.message().find("no device") != std::string::npos);
}

TEST_CASE("clutter of the same and other colors does not fool the assignment") {
  Fixture fx;
  LabData lab = test::defaultLab();
  DeviceLayout cluttered = *lab.device("centrifuge");
  cluttered.name = "cluttered";
  LabelShape stray = cluttered.labels[0];  // a second-hand blue sticker and a cyan one nearby
  stray.x = 0.020;
  stray.y = 0.012;
  cluttered.labels.push_back(stray);
  stray.color = "cyan";
  stray.x = -0.025;
  stray.y = 0.010;
  cluttered.labels.push_back(stray);
  lab.devices.push_back(cluttered);
  SimCamera cam(lab, lab.devices.back());
  cam.setDisplacement({-0.006, 0.004, -3.0 * kDeg});
  YuvFrame f;
  REQUIRE(cam.grab(f));
  Result<Confirmation> c = fx.engine.confirmModel(f, "centrifuge");
  REQUIRE_MESSAGE(c, c.error().message);
  CHECK((c->displacement.translation() - Eigen::Vector3d(-0.006, 0.004, 0.0)).norm() < 0.4e-3);
  CHECK(std::abs(rotZ(c->displacement) + 3.0 * kDeg) < 0.4 * kDeg);
}

TEST_CASE("teachToFile writes a model that the engine then recognises") {
  const LabData& lab = test::defaultLab();
  const ColorSet colors = test::defaultColors();
  SimCamera cam(lab, *lab.device("scanner"), CameraModel{}, 77);
  YuvFrame f;
  REQUIRE(cam.grab(f));
  const std::string dir = (std::filesystem::temp_directory_path() / "labseq_vision_teach").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Result<Model> m = teachToFile(f, colors, "scanner", dir);
  REQUIRE_MESSAGE(m, m.error().message);
  CHECK(std::filesystem::exists(dir + "/scanner.model"));
  VisionEngine engine(test::defaultColors());
  REQUIRE(engine.loadModels(dir));
  cam.setDisplacement({0.003, 0.0, 0.0});
  REQUIRE(cam.grab(f));
  Result<Confirmation> c = engine.confirmModel(f, "scanner");
  REQUIRE_MESSAGE(c, c.error().message);
  CHECK(c->displacement.translation().x() == doctest::Approx(0.003).epsilon(0.1));
  CHECK_FALSE(teachToFile(f, colors, "scanner", "/nonexistent/dir"));
  VisionEngine empty(test::defaultColors());
  CHECK_FALSE(empty.loadModels(dir + "/none"));
}
