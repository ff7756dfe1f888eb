// Planning off the caller's thread (plan_worker.hpp behind ArmController::request* / pollPlan):
// the same motion as the one planned at once, refusals at once, and a dropped plan that leaves
// the arm where it was.
#include "test/devices/arm/rig.hpp"

#include <doctest/doctest.h>

#include <chrono>
#include <string>
#include <thread>

using namespace labseq;
using namespace labseq::arm;
using labseq::arm::test::Rig;

namespace {
// Polls as a server's loop does until the plan is collected (bounded: 10 s).
ActionStatus collect(ArmController& arm) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  ActionStatus s = arm.pollPlan();
  while (arm.planning() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    s = arm.pollPlan();
  }
  return s;
}
}  // namespace

TEST_CASE("a requested move is planned on the worker and runs exactly as the one started at once") {
  Rig now, later;
  const Eigen::Isometry3d target = now.shifted({0.1, 0.05, 0.05});
  REQUIRE(now.arm.startMove(target).ok());
  REQUIRE(later.arm.requestMove(target).ok());
  CHECK(later.arm.planning());
  CHECK_FALSE(later.arm.busy());  // nothing moves while it plans
  REQUIRE(collect(later.arm) == ActionStatus::Running);
  CHECK(later.arm.busy());
  CHECK(later.arm.motion().duration() == now.arm.motion().duration());
  CHECK(later.arm.margin().jointMargin == now.arm.margin().jointMargin);
  CHECK(now.run() == ActionStatus::Succeeded);
  CHECK(later.run() == ActionStatus::Succeeded);
  CHECK((now.arm.joints() - later.arm.joints()).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("what can be refused at once is; a plan the planner refuses fails with its reason") {
  Rig r;
  REQUIRE(r.arm.armStop().ok());
  Result<> braked = r.arm.requestMove(r.shifted({0.05, 0, 0}));
  REQUIRE_FALSE(braked);
  CHECK(braked.error().message.find("braked") != std::string::npos);
  CHECK_FALSE(r.arm.planning());
  REQUIRE(r.arm.armStart().ok());

  REQUIRE(r.arm.requestMove(r.shifted({0.05, 0, 0})).ok());
  Result<> twice = r.arm.requestMovej(r.shifted({0, 0.05, 0}));
  REQUIRE_FALSE(twice);
  CHECK(twice.error().message.find("busy") != std::string::npos);
  REQUIRE(collect(r.arm) == ActionStatus::Running);
  REQUIRE(r.run() == ActionStatus::Succeeded);

  const Eigen::Isometry3d far = r.shifted({2.0, 0, 0});  // out of reach
  Result<> atOnce = r.arm.startMove(far);
  REQUIRE_FALSE(atOnce);
  REQUIRE(r.arm.requestMove(far).ok());  // the planner's refusal needs the plan
  CHECK(collect(r.arm) == ActionStatus::Failed);
  CHECK(std::string(r.arm.planFailure()) == atOnce.error().message);
  CHECK_FALSE(r.arm.busy());
}

TEST_CASE("a cancelled plan never starts; the next request runs once the worker has let it go") {
  Rig r;
  const Joints before = r.arm.joints();
  REQUIRE(r.arm.requestMove(r.shifted({0.1, 0, 0})).ok());
  REQUIRE(r.arm.planning());
  r.arm.cancelPlan();
  CHECK_FALSE(r.arm.planning());
  CHECK(r.arm.pollPlan() == ActionStatus::Idle);
  for (int i = 0; i < 100; ++i) r.arm.step();
  CHECK_FALSE(r.arm.busy());
  CHECK((r.arm.joints() - before).cwiseAbs().maxCoeff() < 1e-6);  // nothing moved for it

  // Refused with InUse only while the dropped plan is still being computed.
  Result<> next = r.arm.requestMove(r.shifted({0.05, 0.05, 0}));
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!next && std::chrono::steady_clock::now() < until) {
    CHECK(next.error().code == ErrorCode::InUse);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    next = r.arm.requestMove(r.shifted({0.05, 0.05, 0}));
  }
  REQUIRE(next.ok());
  REQUIRE(collect(r.arm) == ActionStatus::Running);
  CHECK(r.run() == ActionStatus::Succeeded);
}

TEST_CASE("halt() while the worker plans (from any thread) drops the plan when it arrives") {
  Rig r;
  const Joints before = r.arm.joints();
  REQUIRE(r.arm.requestMove(r.shifted({0.1, 0, 0})).ok());
  std::thread other([&] { r.arm.halt(); });
  other.join();
  CHECK(collect(r.arm) == ActionStatus::Failed);
  CHECK(std::string(r.arm.planFailure()).find("halted") != std::string::npos);
  CHECK_FALSE(r.arm.busy());
  for (int i = 0; i < 100; ++i) r.arm.step();
  CHECK((r.arm.joints() - before).cwiseAbs().maxCoeff() < 1e-6);
  REQUIRE(r.arm.requestMove(r.shifted({0.1, 0, 0})).ok());  // a halt before a request is not one of it
  CHECK(collect(r.arm) == ActionStatus::Running);
  CHECK(r.run() == ActionStatus::Succeeded);
}

TEST_CASE("a requested fmove that hits its force limit fails with the same text as one started at once") {
  Rig now, later;
  for (Rig* r : {&now, &later}) r->world.addPlane(r->arm.tcp().translation() - Eigen::Vector3d(0, 0, 0.03), Eigen::Vector3d::UnitZ(), 5000.0);
  ForceSpec f;
  f.abortAt(kFz, 3.0);
  const Eigen::Isometry3d target = now.shifted({0, 0, -0.06});  // 30 mm into the table
  REQUIRE(now.arm.startFmove(f, target).ok());
  REQUIRE(later.arm.requestFmove(f, target).ok());
  REQUIRE(collect(later.arm) == ActionStatus::Running);
  CHECK(now.run() == ActionStatus::Failed);
  CHECK(later.run() == ActionStatus::Failed);
  CHECK(std::string(later.arm.message()).starts_with("fmove: force limit hit: |fz|"));
  CHECK(std::string(later.arm.message()) == std::string(now.arm.message()));
}
