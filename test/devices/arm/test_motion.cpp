#include "test/devices/arm/rig.hpp"

#include <doctest/doctest.h>

#include <cstdio>
#include <numbers>
#include <string>
#include <utility>

using namespace labseq::arm;
using labseq::ActionStatus;
using labseq::Result;
using labseq::arm::test::Rig;

namespace {
constexpr double kDeg = std::numbers::pi / 180;

void checkArrived(const Rig& r, const Eigen::Isometry3d& goal, const char* what) {
  const Vector6 e = poseError(r.arm.tcp(), goal);
  MESSAGE(std::string(what) << " end pose error: " << e.head<3>().norm() * 1e3 << " mm, "
               << e.tail<3>().norm() / kDeg << " deg");
  CHECK(e.head<3>().norm() < 1e-4);
  CHECK(e.tail<3>().norm() < 0.05 * kDeg);
}
}  // namespace

TEST_CASE("move: Cartesian straight line with slerp reaches its goal") {
  Rig r;
  const Eigen::Isometry3d start = r.arm.tcp();
  const Eigen::Isometry3d goal = r.shifted({0.15, 0.10, -0.08}, {0, 0, 20 * kDeg});
  REQUIRE(r.arm.startMove(goal).ok());
  // The path stays on the straight line between start and goal.
  double offLine = 0;
  const Eigen::Vector3d a = start.translation(), d = (goal.translation() - a).normalized();
  ActionStatus st = ActionStatus::Running;
  while (st == ActionStatus::Running && r.arm.time() < 20) {
    st = r.arm.step();
    const Eigen::Vector3d p = forward(r.model, r.arm.commanded()).translation() - a;
    offLine = std::max(offLine, (p - d * d.dot(p)).norm());
  }
  CHECK(st == ActionStatus::Succeeded);
  CHECK(offLine < 1e-4);
  checkArrived(r, goal, "move");
  CHECK(r.arm.margin().jointMargin > 0);
  CHECK(r.arm.margin().minManipulability > r.model.minManipulability);
}

TEST_CASE("movej: joint interpolated, all joints arrive together") {
  Rig r;
  const Joints q0 = r.arm.joints();
  const Eigen::Isometry3d goal = r.shifted({-0.1, 0.25, 0.1}, {0.3, 0, 0.5});
  REQUIRE(r.arm.startMovej(goal).ok());
  const Joints q1 = r.arm.motion().qGoal;
  const double half = r.arm.motion().duration() / 2;
  while (r.arm.time() < half) r.arm.step();
  // At half time every joint is at half of its own travel (one common path parameter).
  const Joints cmd = r.arm.commanded();
  for (int i = 0; i < kDof; ++i)
    if (std::abs(q1[i] - q0[i]) > 1e-3) CHECK((cmd[i] - q0[i]) / (q1[i] - q0[i]) == doctest::Approx(0.5).epsilon(0.01));
  CHECK(r.run() == ActionStatus::Succeeded);
  checkArrived(r, goal, "movej");
}

TEST_CASE("circle: arc through the via point to the end") {
  Rig r;
  const Eigen::Vector3d c = r.arm.tcp().translation();
  const Eigen::Isometry3d via = r.shifted({0.1, 0.1, 0});
  const Eigen::Isometry3d end = r.shifted({0.2, 0, 0}, {0, 0, 10 * kDeg});
  REQUIRE(r.arm.startCircle(via, end).ok());
  double closestToVia = 1;
  ActionStatus st = ActionStatus::Running;
  while (st == ActionStatus::Running && r.arm.time() < 20) {
    st = r.arm.step();
    const Eigen::Vector3d p = forward(r.model, r.arm.commanded()).translation();
    closestToVia = std::min(closestToVia, (p - via.translation()).norm());
    // Radius of the arc through (c, c+(0.1,0.1,0), c+(0.2,0,0)) is 0.1 around c+(0.1,0,0).
    CHECK((p - c - Eigen::Vector3d(0.1, 0, 0)).norm() == doctest::Approx(0.1).epsilon(1e-3));
  }
  CHECK(st == ActionStatus::Succeeded);
  CHECK(closestToVia < 5e-4);
  checkArrived(r, end, "circle");
}

TEST_CASE("approach from park unfolds into a good configuration; retreat returns to park") {
  Rig r(pa10Model().park);
  Joints q;
  q << 0.8, 0.6, 0.2, 1.4, -0.3, 1.0, 0.4;
  const Eigen::Isometry3d target = forward(r.model, q);
  REQUIRE(r.arm.startApproach(target).ok());
  CHECK(r.arm.motion().count == 2);
  CHECK(r.run() == ActionStatus::Succeeded);
  checkArrived(r, target, "approach");
  // Best joint scope: at least as far from the limits as the configuration we built the target from.
  const auto scope = [&](const Joints& c) {
    return (c - r.model.qMin).cwiseMin(r.model.qMax - c).cwiseQuotient(r.model.qMax - r.model.qMin).minCoeff();
  };
  MESSAGE("approach joint scope " << scope(r.arm.joints()) << " vs " << scope(q) << " of the target's source configuration");
  CHECK(scope(r.arm.joints()) >= scope(q) - 0.02);

  Eigen::Isometry3d up = r.arm.tcp();
  up.translation().z() += 0.1;
  REQUIRE(r.arm.startRetreat(up).ok());
  CHECK(r.run() == ActionStatus::Succeeded);
  CHECK((r.arm.joints() - r.model.park).cwiseAbs().maxCoeff() < 1e-4);
  // approach refuses unless the arm is in park.
  REQUIRE(r.arm.startMovej(q).ok());
  CHECK(r.run() == ActionStatus::Succeeded);
  const Result<> st = r.arm.startApproach(target);
  CHECK(st.error().message.find("park") != std::string::npos);
}

TEST_CASE("refusals happen before anything moves") {
  Rig r;
  const Joints q0 = r.arm.joints();
  const auto nothingMoved = [&] {
    for (int i = 0; i < 50; ++i) r.arm.step();
    CHECK((r.arm.joints() - q0).norm() < 1e-12);
    CHECK_FALSE(r.arm.busy());
  };
  SUBCASE("out of reach") {
    const Result<> st = r.arm.startMove(r.shifted({1.5, 0, 0}));
    MESSAGE(st.error().message);
    CHECK(st.error().message.find("out of reach") != std::string::npos);
    nothingMoved();
  }
  SUBCASE("movej past a joint limit") {
    Joints g = q0;
    g[3] = 2.5;
    const Result<> st = r.arm.startMovej(g);
    MESSAGE(st.error().message);
    CHECK(st.error().message.find("joint 4 would reach 2.500 rad") != std::string::npos);
    CHECK(st.error().message.find("limit 2.391 rad") != std::string::npos);
    nothingMoved();
  }
  SUBCASE("Cartesian move that would turn joint 7 past its limit") {
    Rig r7([] { Joints q = labseq::arm::test::workQ(); q[6] = 250 * kDeg; return q; }());
    Eigen::Isometry3d g = r7.arm.tcp();
    g.linear() = g.linear() * Eigen::AngleAxisd(20 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Result<> st = r7.arm.startMove(g);
    MESSAGE(st.error().message);
    CHECK(st.error().message.find("joint 7 would reach") != std::string::npos);
    CHECK(st.error().message.find("% of the path") != std::string::npos);
  }
  SUBCASE("through a singularity (arm stretched)") {
    Joints q = q0;
    q[3] = 0.01;  // elbow almost straight: the target is reachable but singular
    const Result<> st = r.arm.startMove(forward(r.model, q));
    MESSAGE(st.error().message);
    CHECK(st.error().message.find("singularity") != std::string::npos);
    nothingMoved();
  }
  SUBCASE("joint speed limit") {
    ArmModel slow = r.model;
    slow.qdMax *= 0.05;
    Planner p(slow);
    Motion m;
    const Result<> st = p.planMove(q0, r.shifted({0.2, 0, 0}), 1.0, m);
    MESSAGE(st.error().message);
    CHECK(st.error().message.find("rad/s, limit") != std::string::npos);
  }
  SUBCASE("circle through collinear points") {
    const Result<> st = r.arm.startCircle(r.shifted({0.05, 0, 0}), r.shifted({0.1, 0, 0}));
    CHECK(st.error().message.find("collinear") != std::string::npos);
    nothingMoved();
  }
  SUBCASE("busy") {
    REQUIRE(r.arm.startMove(r.shifted({0.05, 0, 0})).ok());
    CHECK_FALSE(r.arm.startMove(r.shifted({0.1, 0, 0})).ok());
  }
}

TEST_CASE("speed stack scales motion durations and is bounded") {
  Rig r;
  SpeedStack& s = r.arm.speed();
  const Eigen::Isometry3d g = r.shifted({0.1, 0, 0});
  Motion full, half;
  REQUIRE(r.arm.planner().planMove(r.arm.commanded(), g, s.scale(), full).ok());
  REQUIRE(s.push(0.5).ok());
  REQUIRE(s.push(0.5).ok());
  CHECK(s.scale() == doctest::Approx(0.25));
  REQUIRE(s.pop().ok());
  REQUIRE(r.arm.planner().planMove(r.arm.commanded(), g, s.scale(), half).ok());
  CHECK(half.seg[0].profile.a == doctest::Approx(0.5 * full.seg[0].profile.a));
  CHECK(half.seg[0].profile.v <= 0.5 * full.seg[0].profile.v / 0.7);  // triangular: sqrt(0.5)
  CHECK(half.duration() > 1.4 * full.duration());
  REQUIRE(s.pop().ok());
  CHECK(s.scale() == 1.0);
  CHECK_FALSE(s.pop().ok());
  CHECK_FALSE(s.push(0).ok());
  CHECK_FALSE(s.push(1.5).ok());
  for (int i = 0; i < SpeedStack::kMaxDepth; ++i) REQUIRE(s.push(0.99).ok());
  CHECK(s.push(0.99).error().message.find("nested") != std::string::npos);
}

TEST_CASE("gripper reports whether something was grasped") {
  Rig r;
  REQUIRE(r.arm.startGripper(true).ok());
  CHECK(r.run() == ActionStatus::Succeeded);
  CHECK_FALSE(r.arm.grasped());
  REQUIRE(r.arm.startGripper(false).ok());
  CHECK(r.run() == ActionStatus::Succeeded);
  r.world.addObject(r.arm.tcp().translation(), 0.016);
  REQUIRE(r.arm.startGripper(true).ok());
  CHECK(r.run() == ActionStatus::Succeeded);
  CHECK(r.arm.grasped());
  CHECK(r.sim.gripper().read().width == doctest::Approx(0.016));
}

TEST_CASE("a grasped object moves with the fingers until they open, or until it slips") {
  Rig r;
  r.world.addObject(r.arm.tcp().translation(), 0.016);
  REQUIRE(r.arm.startGripper(true).ok());
  REQUIRE(r.run() == ActionStatus::Succeeded);
  Eigen::Isometry3d away = r.arm.tcp();
  away.translation().z() += 0.05;  // 5 cm: far beyond where the object was grasped
  REQUIRE(r.arm.startMove(away).ok());
  REQUIRE(r.run() == ActionStatus::Succeeded);
  CHECK(r.sim.gripper().read().grasped);
  CHECK(r.sim.gripper().read().width == doctest::Approx(0.016));
  r.sim.gripper().slip();
  r.sim.endPeriod(0.5);  // the fingers close on nothing
  CHECK_FALSE(r.sim.gripper().read().grasped);
  CHECK(r.sim.gripper().read().width < 0.001);
}

TEST_CASE("a protective stop of the arm backend fails the motion with its reason, and the arm comes to rest") {
  Rig r;
  const Eigen::Isometry3d start = r.arm.tcp();
  r.sim.setGuard([&](const Eigen::Isometry3d& tcp, char* why, std::size_t size) {
    if ((tcp.translation() - start.translation()).norm() < 0.02) return true;
    std::snprintf(why, size, "collision: the tool met the bench");
    return false;
  });
  REQUIRE(r.arm.startMove(r.shifted({0.10, 0, 0})).ok());
  CHECK(r.run() == ActionStatus::Failed);
  const std::string message = r.arm.message();
  CHECK(message.find("move: collision: the tool met the bench; the arm stopped") == 0);
  CHECK_FALSE(r.arm.busy());
  const double moved = (r.arm.tcp().translation() - start.translation()).norm();
  CHECK(moved > 0.02);
  CHECK(moved < 0.06);  // stopped on the way, well short of the 10 cm goal
  char why[64];
  CHECK_FALSE(r.sim.protectiveStop(why, sizeof why));  // reported once

  // A stop while nothing runs is reported and fails nothing: not the motion that ended before it,
  // nor the next one.
  r.sim.setGuard(nullptr);
  REQUIRE(r.arm.startMove(r.shifted({0, 0.03, 0})).ok());
  REQUIRE(r.run() == ActionStatus::Succeeded);
  bool stop = true;
  r.sim.setGuard([&](const Eigen::Isometry3d&, char* reason, std::size_t size) {
    std::snprintf(reason, size, "a bump while idle");
    return !std::exchange(stop, false);
  });
  CHECK(r.arm.step() == ActionStatus::Succeeded);  // idle: the last result stands
  CHECK_FALSE(stop);                               // the stop was made, and read
  REQUIRE(r.arm.startMove(r.shifted({0, -0.03, 0})).ok());
  CHECK(r.run() == ActionStatus::Succeeded);
}

TEST_CASE("a held object slipping out during a motion stops it: the gripper's reading tells") {
  Rig r;
  r.world.addObject(r.arm.tcp().translation(), 0.016);
  REQUIRE(r.arm.startGripper(true).ok());
  REQUIRE(r.run() == ActionStatus::Succeeded);
  REQUIRE(r.arm.grasped());
  REQUIRE(r.arm.startMove(r.shifted({0, 0, 0.10})).ok());
  for (int i = 0; i < 200; ++i) REQUIRE(r.arm.step() == ActionStatus::Running);
  r.world.objects.clear();  // it is gone from where it was grasped, and from the fingers
  r.sim.gripper().slip();
  CHECK(r.run() == ActionStatus::Failed);
  CHECK(std::string(r.arm.message()).find("move: what the gripper held slipped out of the gripper") == 0);
  CHECK_FALSE(r.arm.grasped());
}
