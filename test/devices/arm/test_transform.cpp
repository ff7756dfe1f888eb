#include "devices/arm/transform.hpp"

#include <doctest/doctest.h>

#include <numbers>

using namespace labseq::arm;

TEST_CASE("coordspec: fixed X then Y then Z, round trip") {
  const double d = std::numbers::pi / 180;
  const Coordspec c{0.1, -0.2, 0.3, 10 * d, 20 * d, 30 * d};
  const Eigen::Isometry3d t = fromCoordspec(c);
  const Eigen::Matrix3d expect = (Eigen::AngleAxisd(30 * d, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(20 * d, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(10 * d, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
  CHECK((t.linear() - expect).norm() < 1e-12);
  const Coordspec back = toCoordspec(t);
  for (int i = 0; i < 6; ++i) CHECK(back[i] == doctest::Approx(c[i]).epsilon(1e-12));
  // The lidgrip example of the language contract: 0 0 120mm 0 180deg 0 turns z to -z.
  const Eigen::Isometry3d lid = fromCoordspec({0, 0, 0.12, 0, std::numbers::pi, 0});
  CHECK((lid.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(0, 0, -1)).norm() < 1e-12);
}

TEST_CASE("interpolate: slerp halfway and pose_error") {
  const Eigen::Isometry3d a = fromCoordspec({0, 0, 0, 0, 0, 0});
  const Eigen::Isometry3d b = fromCoordspec({1, 2, 3, 0, 0, std::numbers::pi / 2});
  const Eigen::Isometry3d m = interpolate(a, b, 0.5);
  CHECK((m.translation() - Eigen::Vector3d(0.5, 1, 1.5)).norm() < 1e-12);
  CHECK(rotationAngle(a.linear(), m.linear()) == doctest::Approx(std::numbers::pi / 4));
  const Vector6 e = poseError(a, b);
  CHECK(e[5] == doctest::Approx(std::numbers::pi / 2));
  CHECK(e.segment<2>(3).norm() < 1e-12);
  // Near pi the rotation vector must stay accurate.
  const Eigen::Isometry3d c = fromCoordspec({0, 0, 0, std::numbers::pi - 1e-9, 0, 0});
  CHECK(poseError(a, c).tail<3>().norm() == doctest::Approx(std::numbers::pi - 1e-9));
}
