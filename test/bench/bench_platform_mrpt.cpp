// Anchor for the EKF figure: MRPT's range-bearing EKF (mrpt::slam::CRangeBearingKFSLAM2D, Debian
// libmrpt-slam-dev) against our Ekf, 20 reflectors in view, in the same run and interleaved step
// by step so both see the same machine load.
//   build/test/devices/platform/bench_platform_mrpt      (built only when CMake finds MRPT's slam module)
//
// Ours: exactly bench_platform's EKF figure (Ekf::updateReflectors on 20 detections of 20
// landmarks, 48 states, association by Mahalanobis gate), plus the full step including
// predict + wheel + gyro updates.
// MRPT: processActionObservation with an odometry increment (CActionRobotMovement2D, Gaussian
// model) and a CObservationBearingRange holding 20 detections with landmarkID set (known data
// association), after a warm-up that inserted the 20 landmarks (43 states: 3 + 2 x 20). Its
// step is prediction + update, so the fair comparison is with our full step.
#include "devices/platform/ekf.hpp"

#include <benchmark/benchmark.h>

#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservationBearingRange.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPosePDFGaussian.h>
#include <mrpt/slam/CRangeBearingKFSLAM2D.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace labseq::platform;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kLandmarks = 20;
constexpr int kSteps = 3000;
constexpr int kWarmup = 50;

double usSince(Clock::time_point t0) { return std::chrono::duration<double, std::micro>(Clock::now() - t0).count(); }

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

std::vector<Vec2> landmarks() {
  std::vector<Vec2> lm;
  for (int i = 0; i < kLandmarks; ++i)
    lm.emplace_back(4 + 3.5 * std::cos(2 * M_PI * (i + 0.5) / kLandmarks), 3 + 2.5 * std::sin(2 * M_PI * (i + 0.5) / kLandmarks));
  return lm;
}

// Our filter, set up as in bench_platform.cpp's benchEkf().
struct Ours {
  Ekf base;
  std::vector<Detection> det;

  explicit Ours(const std::vector<Vec2>& lm) {
    const Pose2 truth{4.0, 3.0, 0.0};  // no reflector in the scanners' blind spots at the sides
    base.reset(truth, 0.01, 0.005, lm);
    std::mt19937 rng(5);
    std::normal_distribution<double> n(0, 1);
    for (const Vec2& f : lm)
      for (int k = 0; k < 2; ++k) {
        const ScannerMount& m = base.config().scanners[k];
        const double c = std::cos(truth.phi), s = std::sin(truth.phi);
        const Vec2 d = f - Vec2(truth.x + c * m.x - s * m.y, truth.y + s * m.x + c * m.y);
        const double b = wrapAngle(std::atan2(d.y(), d.x()) - truth.phi - m.theta);
        if (std::abs(b) <= M_PI / 2) det.push_back({d.norm() + 0.004 * n(rng), b + 0.002 * n(rng), static_cast<uint8_t>(k)});
      }
  }
};

// MRPT's filter: the robot turns in place at the centre of the landmark ring (MRPT's frame starts
// at the robot: landmarks relative to (4, 3)); one sensor at the robot centre, 360 deg view.
struct Mrpt {
  mrpt::slam::CRangeBearingKFSLAM2D slam;
  std::vector<Vec2> lm;
  mrpt::poses::CPose2D truth{0, 0, 0};
  std::mt19937 rng{11};
  std::normal_distribution<double> n{0, 1};
  mrpt::obs::CActionRobotMovement2D::TMotionModelOptions motion;

  explicit Mrpt(const std::vector<Vec2>& world) {
    for (const Vec2& f : world) lm.emplace_back(f.x() - 4.0, f.y() - 3.0);
    slam.options.stdSensorRange = 0.005f;  // as our EkfConfig
    slam.options.stdSensorYaw = 0.0025f;
    slam.KF_options.method = mrpt::bayes::kfEKFNaive;
    slam.KF_options.enableProfiler = false;
    slam.KF_options.verbosityLevel = mrpt::system::LVL_ERROR;
    slam.setMinLoggingLevel(mrpt::system::LVL_ERROR);
    motion.modelSelection = mrpt::obs::CActionRobotMovement2D::mmGaussian;
  }

  // One step's inputs: an odometry increment (turn by 0.01 rad, reading with noise) and the 20
  // detections from the new true pose.
  void makeInputs(mrpt::obs::CActionCollection::Ptr& acts, mrpt::obs::CSensoryFrame::Ptr& sf) {
    const mrpt::poses::CPose2D inc(0, 0, 0.01);
    truth = truth + inc;
    acts = mrpt::obs::CActionCollection::Create();
    mrpt::obs::CActionRobotMovement2D odo;
    odo.computeFromOdometry(mrpt::poses::CPose2D(0.0005 * n(rng), 0.0005 * n(rng), 0.01 + 0.0005 * n(rng)), motion);
    acts->insert(odo);

    auto obs = mrpt::obs::CObservationBearingRange::Create();
    obs->minSensorDistance = 0;
    obs->maxSensorDistance = 15;
    obs->fieldOfView_yaw = static_cast<float>(2 * M_PI);
    obs->fieldOfView_pitch = 0;
    obs->validCovariances = false;
    obs->sensorStdRange = 0.005f;
    obs->sensorStdYaw = 0.0025f;
    obs->sensorStdPitch = 0;
    obs->sensedData.resize(lm.size());
    for (size_t i = 0; i < lm.size(); ++i) {
      const double dx = lm[i].x() - truth.x(), dy = lm[i].y() - truth.y();
      auto& m = obs->sensedData[i];
      m.range = static_cast<float>(std::hypot(dx, dy) + 0.004 * n(rng));
      m.yaw = static_cast<float>(wrapAngle(std::atan2(dy, dx) - truth.phi()) + 0.002 * n(rng));
      m.pitch = 0;
      m.landmarkID = static_cast<int32_t>(i);
    }
    sf = mrpt::obs::CSensoryFrame::Create();
    sf->insert(obs);
  }
};

}  // namespace

int main() {
  const std::vector<Vec2> lm = landmarks();
  Ours ours(lm);
  Mrpt mrptKf(lm);

  mrpt::obs::CActionCollection::Ptr acts;
  mrpt::obs::CSensoryFrame::Ptr sf;
  for (int i = 0; i < kWarmup; ++i) {  // the first step inserts the 20 landmarks
    mrptKf.makeInputs(acts, sf);
    mrptKf.slam.processActionObservation(acts, sf);
  }
  std::vector<mrpt::math::TPoint2D> lmEst;
  {
    mrpt::poses::CPosePDFGaussian pose;
    std::map<unsigned int, mrpt::maps::CLandmark::TLandmarkID> ids;
    mrpt::math::CVectorDouble state;
    mrpt::math::CMatrixDouble cov;
    mrptKf.slam.getCurrentState(pose, lmEst, ids, state, cov);
    std::printf("MRPT after warm-up: %zu landmarks in the map, %zu states\n", lmEst.size(), static_cast<size_t>(state.size()));
  }

  std::vector<double> ourUpdate, ourStep, mrptStep;
  int accepted = 0;
  for (int i = 0; i < kSteps; ++i) {
    // Ours (the filter copied from the same prior every time, as in bench_platform).
    Ekf ekf = ours.base;
    auto t0 = Clock::now();
    accepted = ekf.updateReflectors(ours.det.data(), static_cast<int>(ours.det.size()));
    benchmark::ClobberMemory();
    const double u = usSince(t0);
    t0 = Clock::now();
    ekf.predict(0.01);
    ekf.updateWheels(1.0, 1.1);
    ekf.updateGyro(0.02);
    benchmark::ClobberMemory();
    ourUpdate.push_back(u);
    ourStep.push_back(u + usSince(t0));
    benchmark::DoNotOptimize(ekf.pose().x);

    // MRPT (inputs built outside the timed region).
    mrptKf.makeInputs(acts, sf);
    t0 = Clock::now();
    mrptKf.slam.processActionObservation(acts, sf);
    mrptStep.push_back(usSince(t0));
  }

  mrpt::poses::CPosePDFGaussian pose;
  mrptKf.slam.getCurrentRobotPose(pose);
  const auto& da = mrptKf.slam.getLastDataAssociation();
  const double mu = quantile(ourUpdate, 0.5), ms = quantile(ourStep, 0.5), mm = quantile(mrptStep, 0.5);
  std::printf("FIGURE ekf_update_20_reflectors (ours): median %.1f us (p95 %.1f us), %d of %zu detections associated, %d states\n",
              mu, quantile(ourUpdate, 0.95), accepted, ours.det.size(), ours.base.states());
  std::printf("FIGURE ekf_step_20_reflectors (ours, predict + wheels + gyro + reflectors): median %.1f us (p95 %.1f us)\n", ms,
              quantile(ourStep, 0.95));
  std::printf("FIGURE mrpt_CRangeBearingKFSLAM2D_step_20_landmarks (odometry + 20 range-bearing, known IDs): median %.1f us (p95 %.1f us), "
              "%zu states, last step %zu associations, pose vs truth %.1f mm / %.2f mrad\n",
              mm, quantile(mrptStep, 0.95), 3 + 2 * lmEst.size(), da.results.associations.size(),
              1e3 * std::hypot(pose.mean.x() - mrptKf.truth.x(), pose.mean.y() - mrptKf.truth.y()),
              1e3 * std::abs(wrapAngle(pose.mean.phi() - mrptKf.truth.phi())));
  std::printf("FIGURE ratio MRPT step / our update: %.1fx; MRPT step / our full step: %.1fx (medians, %d interleaved steps each)\n",
              mm / mu, mm / ms, kSteps);
  return 0;
}
