// The vision look worker (look_worker.hpp): a look handed to its thread gives exactly the answer
// of the same look made at once; one look at a time; a cancelled look is dropped.
#include <doctest/doctest.h>

#include <chrono>
#include <numbers>
#include <thread>

#include "devices/vision/engine.hpp"
#include "devices/vision/look_worker.hpp"
#include "devices/vision/sim_camera.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq::vision;
using labseq::ActionStatus;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Fixture {
  VisionEngine engine{test::defaultColors()};
  Fixture() { REQUIRE(engine.loadModels(test::kModelDir)); }
};

// Polls as a server's loop does, until the look leaves Running (bounded: 10 s).
ActionStatus collect(const LookWorker& w) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  ActionStatus s = w.poll();
  while (s == ActionStatus::Running && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    s = w.poll();
  }
  return s;
}

}  // namespace

TEST_CASE("a look on the worker answers what the same look made at once answers") {
  Fixture sync, async;
  const DeviceLayout& pipette = *test::defaultLab().device("pipette");
  const Displacement d{0.004, -0.002, 3.0 * kDeg};
  SimCamera camA(test::defaultLab(), pipette, CameraModel{}, 7), camB(test::defaultLab(), pipette, CameraModel{}, 7);
  camA.setDisplacement(d);
  camB.setDisplacement(d);
  YuvFrame f;
  REQUIRE(camA.grab(f));
  auto want = sync.engine.confirmModel(f, "pipette");
  REQUIRE_MESSAGE(want, want.error().message);

  LookWorker w(async.engine);
  CHECK(w.poll() == ActionStatus::Idle);
  REQUIRE(w.confirmModel(camB, "pipette"));
  REQUIRE(collect(w) == ActionStatus::Succeeded);
  const LookOutcome& o = w.outcome();
  REQUIRE(o.grabbed);
  REQUIRE(o.model);
  REQUIRE_MESSAGE(*o.model, o.model->error().message);
  CHECK_FALSE(o.region);
  CHECK((*o.model)->lse == want->lse);
  CHECK((*o.model)->displacement.isApprox(want->displacement, 0.0));
  CHECK(async.engine.regions().size() == sync.engine.regions().size());  // the engine's pictures are this look's

  // The next look of another kind replaces the answer; a refusal comes back as the engine's.
  REQUIRE(w.centerRegion(camB, "nosuchcolor"));
  REQUIRE(collect(w) == ActionStatus::Succeeded);
  REQUIRE(w.outcome().region);
  CHECK_FALSE(w.outcome().model);
  REQUIRE_FALSE(*w.outcome().region);
  CHECK(w.outcome().region->error().message == sync.engine.centerRegion(f, "nosuchcolor").error().message);
}

TEST_CASE("one look at a time; a cancelled look is dropped and the worker takes the next") {
  Fixture fx;
  const DeviceLayout& centrifuge = *test::defaultLab().device("centrifuge");
  SimCamera cam(test::defaultLab(), centrifuge, CameraModel{}, 3);
  LookWorker w(fx.engine);
  REQUIRE(w.confirmModel(cam, "centrifuge"));
  CHECK(w.busy());
  CHECK_FALSE(w.confirmModel(cam, "centrifuge"));  // refused: the slot is taken, nothing changes
  w.cancel();
  CHECK(w.poll() == ActionStatus::Idle);  // dropped at once for the caller
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (w.busy() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  CHECK_FALSE(w.busy());
  CHECK(w.poll() == ActionStatus::Idle);  // the dropped look's answer never shows
  REQUIRE(w.confirmModel(cam, "centrifuge"));
  REQUIRE(collect(w) == ActionStatus::Succeeded);
  REQUIRE(w.outcome().model);
  CHECK_MESSAGE(*w.outcome().model, w.outcome().model->error().message);
}
