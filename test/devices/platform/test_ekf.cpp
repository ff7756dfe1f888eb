#include "devices/platform/dry_run.hpp"
#include "devices/platform/ekf.hpp"

#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>

#include <random>

using namespace labseq::platform;

namespace {

// Exact range/bearing of a landmark seen from a pose through a scanner mount.
Detection sees(const Pose2& p, const ScannerMount& m, const Vec2& f, uint8_t scanner) {
  const double c = std::cos(p.phi), s = std::sin(p.phi);
  const Vec2 sp(p.x + c * m.x - s * m.y, p.y + s * m.x + c * m.y);
  const Vec2 d = f - sp;
  return {d.norm(), wrapAngle(std::atan2(d.y(), d.x()) - p.phi - m.theta), scanner};
}

std::vector<Vec2> ringOfLandmarks(int n) {
  std::vector<Vec2> out;
  for (int i = 0; i < n; ++i) out.emplace_back(4 + 3.5 * std::cos(2 * M_PI * i / n), 3 + 2.5 * std::sin(2 * M_PI * i / n));
  return out;
}

}  // namespace

TEST_CASE("EKF converges from a 20 cm / 3 degree initial error with noisy measurements") {
  auto map = Map::load("scripts/lab.map");
  REQUIRE(map.ok());
  DryRun dr(*map);
  const Pose2 truth{3.0, 4.2, 0.3};
  dr.sim.setPose(truth);
  dr.platform.setPose({truth.x + 0.15, truth.y - 0.13, truth.phi + 0.05}, 0.3, 0.1);
  for (int i = 0; i < 200; ++i) dr.step(0.01);
  const Pose2 e = dr.platform.pose();
  CHECK(std::hypot(e.x - truth.x, e.y - truth.y) < 0.003);
  CHECK(std::abs(wrapAngle(e.phi - truth.phi)) < 0.2 * M_PI / 180);
  const Eigen::Matrix3d P = dr.platform.ekf().poseCovariance();
  CHECK(std::sqrt(P(0, 0)) < 0.003);  // and it knows it
}

TEST_CASE("data association rejects a spurious reflector and keeps the right ones") {
  const auto lm = ringOfLandmarks(12);
  Ekf ekf;
  const Pose2 truth{4.0, 3.0, 0.2};
  ekf.reset(truth, 0.01, 0.005, lm);
  std::vector<Detection> det;
  for (const Vec2& f : lm)
    for (int k = 0; k < 2; ++k) {
      Detection d = sees(truth, ekf.config().scanners[k], f, static_cast<uint8_t>(k));
      if (std::abs(d.bearing) <= M_PI / 2) det.push_back(d);
    }
  const size_t real = det.size();
  // A shiny door handle 12 cm from reflector 3: close enough for the pre-filter, far in Mahalanobis terms.
  det.insert(det.begin(), sees(truth, ekf.config().scanners[0], lm[3] + Vec2(0.12, 0.0), 0));
  if (std::abs(det.front().bearing) > M_PI / 2) det.front() = sees(truth, ekf.config().scanners[1], lm[3] + Vec2(0.12, 0.0), 1);
  const int accepted = ekf.updateReflectors(det.data(), static_cast<int>(det.size()));
  CHECK(accepted == static_cast<int>(real));
  CHECK(ekf.rejected() == 1);
  CHECK(std::hypot(ekf.pose().x - truth.x, ekf.pose().y - truth.y) < 1e-3);
}

TEST_CASE("spurious reflector in the simulation does not disturb the estimate") {
  auto map = Map::load("scripts/lab.map");
  REQUIRE(map.ok());
  DryRun dr(*map);
  dr.place({3.0, 4.2, 0.0});
  dr.sim.addSpuriousReflector({5.5, 4.5});
  dr.sim.addSpuriousReflector({1.0, 4.9});
  for (int i = 0; i < 200; ++i) dr.step(0.01);
  CHECK(dr.platform.ekf().rejected() >= 2 * 70);  // both seen in every scan and rejected
  const Pose2 e = dr.platform.pose();
  CHECK(std::hypot(e.x - 3.0, e.y - 4.2) < 0.003);
}

TEST_CASE("Joseph updates keep the covariance symmetric and positive definite") {
  const auto lm = ringOfLandmarks(20);
  Ekf ekf;
  ekf.reset({4, 3, 0}, 0.05, 0.05, lm);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  Pose2 truth{4, 3, 0};
  for (int k = 0; k < 400; ++k) {
    ekf.predict(0.01);
    ekf.updateWheels(1.0 + 0.01 * n(rng), 1.2 + 0.01 * n(rng));
    ekf.updateGyro(0.04 + 0.003 * n(rng));
    if (k % 4 == 0) {
      std::vector<Detection> det;
      for (const Vec2& f : lm) {
        Detection d = sees(truth, ekf.config().scanners[0], f, 0);
        d.range += 0.005 * n(rng);
        if (std::abs(d.bearing) <= M_PI / 2) det.push_back(d);
      }
      ekf.updateReflectors(det.data(), static_cast<int>(det.size()));
    }
  }
  const Ekf::Mat P = ekf.covariance();
  CHECK((P - P.transpose()).cwiseAbs().maxCoeff() == 0.0);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(P);
  CHECK(es.eigenvalues().minCoeff() > 0);
  CHECK(ekf.states() == 8 + 40);
}

TEST_CASE("pose on demand extrapolates between updates") {
  Ekf ekf;
  ekf.reset({0, 0, 0}, 0.01, 0.01, {});
  for (int k = 0; k < 100; ++k) {
    ekf.predict(0.01);
    ekf.updateWheels(5.0, 5.0);  // 0.5 m/s straight
  }
  const Pose2 now = ekf.pose(), later = ekf.poseAhead(0.02);
  CHECK(later.x - now.x == doctest::Approx(0.5 * 0.02).epsilon(0.02));
  CHECK(ekf.speed() == doctest::Approx(0.5).epsilon(0.01));
}
