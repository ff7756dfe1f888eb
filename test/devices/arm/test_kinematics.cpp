#include "devices/arm/ik.hpp"
#include "devices/arm/transform.hpp"

#include <doctest/doctest.h>

#include <random>

using namespace labseq::arm;

namespace {
Joints randomQ(const ArmModel& m, std::mt19937& rng) {
  Joints q;
  for (int i = 0; i < kDof; ++i) q[i] = std::uniform_real_distribution<>(m.qMin[i], m.qMax[i])(rng);
  return q;
}
}  // namespace

TEST_CASE("FK: straight-up zero configuration") {
  const ArmModel m = pa10Model();
  const Eigen::Isometry3d t = forward(m, Joints::Zero());
  CHECK((t.translation() - Eigen::Vector3d(0, 0, 0.317 + 0.45 + 0.48 + 0.07 + 0.15)).norm() < 1e-12);
}

TEST_CASE("Jacobian matches numerical differentiation of FK") {
  const ArmModel m = pa10Model();
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Joints q = randomQ(m, rng);
    Eigen::Isometry3d pose;
    Jacobian j;
    forwardJacobian(m, q, pose, j);
    CHECK((pose.matrix() - forward(m, q).matrix()).norm() < 1e-12);
    const double h = 1e-6;
    for (int i = 0; i < kDof; ++i) {
      Joints qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Vector6 col = poseError(forward(m, qm), forward(m, qp)) / (2 * h);
      CHECK((col - j.col(i)).norm() < 1e-6);
    }
  }
}

TEST_CASE("IK round trip from one fixed seed, solutions inside limits") {
  const ArmModel m = pa10Model();
  const IkSolver ik(m);
  std::mt19937 rng(7);
  int ok = 0;
  const int n = 500;
  for (int trial = 0; trial < n; ++trial) {
    const Joints q = randomQ(m, rng);
    const Eigen::Isometry3d target = forward(m, q);
    Joints sol;
    const IkResult r = ik.solve(target, m.park, sol);
    CHECK(jointLimitMargin(m, sol).margin >= 0);
    if (!r.ok) continue;
    const Vector6 e = poseError(forward(m, sol), target);
    CHECK(e.head<3>().norm() < 1e-4);
    CHECK(e.tail<3>().norm() < 1.745e-4);
    ++ok;
  }
  CHECK(ok >= n * 99 / 100);
}

TEST_CASE("IK from a nearby seed stays near it (redundancy resolved towards the seed)") {
  const ArmModel m = pa10Model();
  const IkSolver ik(m);
  Joints q = m.park;
  q[2] = 0.3;
  Eigen::Isometry3d target = forward(m, q);
  target.translation().x() += 0.01;
  Joints sol;
  REQUIRE(ik.solve(target, q, sol).ok);
  CHECK((sol - q).norm() < 0.1);
}

TEST_CASE("IK refuses an unreachable pose") {
  const ArmModel m = pa10Model();
  const IkSolver ik(m);
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() = Eigen::Vector3d(2.0, 0, 0.3);
  Joints sol;
  CHECK_FALSE(ik.solve(target, m.park, sol).ok);
  CHECK(jointLimitMargin(m, sol).margin >= 0);
}

TEST_CASE("working configuration figures (printed)") {
  const ArmModel m = pa10Model();
  Joints q;
  q << 0, 0.5, 0, 1.5, 0, 1.1, 0;
  Eigen::Isometry3d p;
  Jacobian j;
  forwardJacobian(m, q, p, j);
  MESSAGE("work tcp " << p.translation().transpose() << " manip " << manipulability(j));
  forwardJacobian(m, m.park, p, j);
  MESSAGE("park tcp " << p.translation().transpose() << " manip " << manipulability(j));
  CHECK(manipulability(j) > m.minManipulability);
}
