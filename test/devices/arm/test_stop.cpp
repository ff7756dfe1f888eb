#include "test/devices/arm/rig.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace labseq::arm;
using labseq::ActionStatus;
using labseq::arm::test::Rig;

TEST_CASE("halt mid-motion: controlled deceleration on the path, then failure") {
  Rig r;
  const Eigen::Isometry3d goal = r.shifted({0, 0.3, 0});
  REQUIRE(r.arm.startMove(goal).ok());
  while (r.arm.time() < 0.8) r.arm.step();
  const double vBefore = r.arm.motion().seg[0].profile.v;
  r.arm.halt();
  r.arm.step();  // takes effect in this period
  CHECK(r.arm.busy());
  const double decelTime = vBefore / r.arm.motion().seg[0].profile.a;
  const double t0 = r.arm.time();
  CHECK(r.run() == ActionStatus::Failed);
  CHECK(r.arm.time() - t0 <= decelTime + 0.002);
  CHECK(std::string(r.arm.message()).find("halted") != std::string::npos);
  // Stopped short of the goal, on the line (y, z unchanged).
  const Eigen::Vector3d p = forward(r.model, r.arm.commanded()).translation();
  CHECK((goal.translation() - p).norm() > 0.01);
  CHECK(std::abs(p.x() - goal.translation().x()) < 1e-4);
}

TEST_CASE("emergency stop mid-motion stops within one control period") {
  Rig r;
  REQUIRE(r.arm.startMove(r.shifted({0, 0.3, 0})).ok());
  while (r.arm.time() < 0.5) r.arm.step();
  r.arm.estop();
  CHECK(r.arm.step() == ActionStatus::Failed);
  CHECK(r.sim.brakesEngaged());
  CHECK(r.arm.estopped());
  const Joints q = r.arm.joints();
  for (int i = 0; i < 100; ++i) r.arm.step();
  CHECK((r.arm.joints() - q).norm() == 0.0);
  CHECK(std::string(r.arm.message()).find("emergency stop") != std::string::npos);
  // Nothing starts until the estop is reset and the brakes released.
  CHECK_FALSE(r.arm.startMove(r.shifted({0.01, 0, 0})).ok());
  r.arm.resetEstop();
  CHECK_FALSE(r.arm.startMove(r.shifted({0.01, 0, 0})).ok());
  REQUIRE(r.arm.armStart().ok());
  REQUIRE(r.arm.startMove(r.shifted({0.01, 0, 0})).ok());
  CHECK(r.run() == ActionStatus::Succeeded);
}
