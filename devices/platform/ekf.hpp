// Extended Kalman filter localization (paper section III-A).
// State  x = (wR, wL, xdot, ydot, phidot, x, y, phi, xf1, yf1, ..., xfi, yfi)
// Inputs z = (wR, wL, gyro rate, d_f1, alpha_f1, ..., d_fi, alpha_fi), processed sequentially:
// each scalar or 2-D measurement touches at most five state entries, so every update is an
// O(n^2) rank-1/rank-2 Joseph-form correction on preallocated fixed-capacity matrices.
#pragma once

#include "devices/platform/geometry.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace labseq::platform {

inline constexpr int kMaxLandmarks = 40;
inline constexpr int kRobotStates = 8;
inline constexpr int kMaxStates = kRobotStates + 2 * kMaxLandmarks;

struct ScannerMount {
  double x = 0, y = 0, theta = 0;  // in the platform frame
};

// One reflector seen by a laser scanner, in that scanner's frame.
struct Detection {
  double range = 0, bearing = 0;
  uint8_t scanner = 0;
};

struct EkfConfig {
  double wheelRadius = 0.10;  // m
  double track = 0.50;         // m between the wheels
  double wheelAccelSigma = 4.0;  // rad/s^2 per sqrt(s): random walk of the wheel speeds
  double slipSigma = 0.02;        // relative ground speed uncertainty from wheel slip
  double odoSigma = 0.01;         // rad/s
  double gyroSigma = 0.003;       // rad/s
  double rangeSigma = 0.005;      // m
  double bearingSigma = 0.0025;   // rad
  double landmarkSigma = 0.002;   // m, initial uncertainty of surveyed reflector positions
  double gate = 9.21;              // chi-square, 2 dof, 99 %: larger Mahalanobis distance is rejected
  ScannerMount scanners[2] = {{0.30, 0.0, 0.0}, {-0.30, 0.0, M_PI}};
};

class Ekf {
 public:
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStates, 1>;
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxStates, kMaxStates>;
  using NMat2 = Eigen::Matrix<double, Eigen::Dynamic, 2, 0, kMaxStates, 2>;

  explicit Ekf(EkfConfig config = {}) : cfg_(config) {}
  // Starts at pose with the given 1-sigma uncertainties; landmarks are the map's reflectors.
  void reset(const Pose2& pose, double sigmaXy, double sigmaPhi, const std::vector<Vec2>& landmarks);

  void predict(double dt);
  void updateWheels(double omegaRight, double omegaLeft);
  void updateGyro(double rate);
  // Associates each detection with the nearest landmark by Mahalanobis distance (gated, each
  // landmark used at most once per call) and applies the accepted ones. Returns how many.
  int updateReflectors(const Detection* detections, int count);

  Pose2 pose() const { return {x_(5), x_(6), x_(7)}; }
  // The pose extrapolated dt seconds ahead with the current velocities (no state change).
  Pose2 poseAhead(double dt) const;
  double speed() const;      // forward speed, m/s
  double turnRate() const;  // rad/s
  Eigen::Matrix3d poseCovariance() const;
  int states() const { return n_; }
  int rejected() const { return rejected_; }  // detections rejected by the gate since reset()
  const Vec& state() const { return x_; }
  const Mat& covariance() const { return P_; }
  const EkfConfig& config() const { return cfg_; }

 private:
  // scalar_update and apply_update read P through its lower triangle and update only that;
  // the public update_* functions mirror() once at their end.
  void scalarUpdate(int index, double z, double r);
  void mirror();
  void symCol(int c, double* out) const;
  void applyUpdate(const int* idx, const double (*h)[5], const double* nu, const Eigen::Matrix2d& R);
  // Predicted range/bearing of landmark l for a scanner and its Jacobian wrt (x, y, phi, xf, yf).
  void observe(int l, const ScannerMount& m, double& range, double& bearing, double (*h)[5]) const;

  EkfConfig cfg_;
  int n_ = kRobotStates;
  Vec x_;
  Mat P_;
  NMat2 A_, K_, C_;  // scratch: P H^T, gain, Joseph residual
  Eigen::Matrix<double, kMaxStates, 1> used_, col_;
  int rejected_ = 0;
};

}  // namespace labseq::platform
