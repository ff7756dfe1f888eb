#include "devices/platform/ekf.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace labseq::platform {
namespace {
enum : int { WR = 0, WL = 1, XD = 2, YD = 3, PD = 4, X = 5, Y = 6, PHI = 7 };

// Lower triangle of P -= K A^T + C K^T for m = 1 or 2 columns (column-major, leading dimension
// ld). Plain loops so that the AVX2 clone (picked at run time where the CPU has it) vectorizes.
__attribute__((target_clones("avx2", "default"))) void josephLower(double* __restrict P, int ld, int n, int m,
                                                                    const double* __restrict K,
                                                                    const double* __restrict A,
                                                                    const double* __restrict C, int lds) {
  const double* k0 = K;
  const double* k1 = K + lds;
  const double* a0 = A;
  const double* a1 = A + lds;
  const double* c0 = C;
  const double* c1 = C + lds;
  for (int j = 0; j < n; ++j) {
    double* col = P + static_cast<ptrdiff_t>(j) * ld;
    if (m == 1) {
      const double aj = a0[j], kj = k0[j];
      for (int i = j; i < n; ++i) col[i] -= k0[i] * aj + c0[i] * kj;
    } else {
      const double a0j = a0[j], a1j = a1[j], k0j = k0[j], k1j = k1[j];
      for (int i = j; i < n; ++i) col[i] -= k0[i] * a0j + k1[i] * a1j + c0[i] * k0j + c1[i] * k1j;
    }
  }
}
}  // namespace

// Within a batch of updates only the lower triangle of P is kept current; this restores the rest.
void Ekf::mirror() {
  for (int j = 0; j < n_; ++j) P_.row(j).tail(n_ - j) = P_.col(j).tail(n_ - j).transpose();
}

// Column c of the symmetric P read from its lower triangle.
void Ekf::symCol(int c, double* out) const {
  for (int i = 0; i < c; ++i) out[i] = P_(c, i);
  for (int i = c; i < n_; ++i) out[i] = P_(i, c);
}

void Ekf::reset(const Pose2& pose, double sigmaXy, double sigmaPhi, const std::vector<Vec2>& landmarks) {
  const int nl = std::min<int>(static_cast<int>(landmarks.size()), kMaxLandmarks);
  n_ = kRobotStates + 2 * nl;
  x_.setZero(n_);
  P_.setZero(n_, n_);
  A_.setZero(n_, 2);
  K_.setZero(n_, 2);
  C_.setZero(n_, 2);
  x_(X) = pose.x;
  x_(Y) = pose.y;
  x_(PHI) = pose.phi;
  for (int i = 0; i < 5; ++i) P_(i, i) = 1e-4;
  P_(X, X) = P_(Y, Y) = sigmaXy * sigmaXy;
  P_(PHI, PHI) = sigmaPhi * sigmaPhi;
  for (int l = 0; l < nl; ++l) {
    x_(kRobotStates + 2 * l) = landmarks[static_cast<size_t>(l)].x();
    x_(kRobotStates + 2 * l + 1) = landmarks[static_cast<size_t>(l)].y();
    P_(kRobotStates + 2 * l, kRobotStates + 2 * l) = cfg_.landmarkSigma * cfg_.landmarkSigma;
    P_(kRobotStates + 2 * l + 1, kRobotStates + 2 * l + 1) = cfg_.landmarkSigma * cfg_.landmarkSigma;
  }
  rejected_ = 0;
}

double Ekf::speed() const { return cfg_.wheelRadius * (x_(WR) + x_(WL)) / 2; }
double Ekf::turnRate() const { return cfg_.wheelRadius * (x_(WR) - x_(WL)) / cfg_.track; }

Pose2 Ekf::poseAhead(double dt) const {
  const double v = speed(), w = turnRate();
  const double mid = x_(PHI) + 0.5 * w * dt;
  return {x_(X) + v * dt * std::cos(mid), x_(Y) + v * dt * std::sin(mid), wrapAngle(x_(PHI) + w * dt)};
}

Eigen::Matrix3d Ekf::poseCovariance() const { return P_.block<3, 3>(X, X); }

void Ekf::predict(double dt) {
  const double r = cfg_.wheelRadius, b = cfg_.track;
  const double v = speed(), w = turnRate();
  const double phi = x_(PHI);
  const double mid = phi + 0.5 * w * dt;
  const double phin = phi + w * dt;
  const double cm = std::cos(mid), sm = std::sin(mid), cn = std::cos(phin), sn = std::sin(phin);
  const double dv[2] = {r / 2, r / 2}, dw[2] = {r / b, -r / b};

  // Robot block Jacobian; landmark states are constant.
  Eigen::Matrix<double, 8, 8> F = Eigen::Matrix<double, 8, 8>::Zero();
  F(WR, WR) = F(WL, WL) = 1;
  for (int k = 0; k < 2; ++k) {
    const double dphi = dt * dw[k];
    F(XD, k) = cn * dv[k] - v * sn * dphi;
    F(YD, k) = sn * dv[k] + v * cn * dphi;
    F(PD, k) = dw[k];
    F(X, k) = dt * cm * dv[k] - v * dt * sm * 0.5 * dphi;
    F(Y, k) = dt * sm * dv[k] + v * dt * cm * 0.5 * dphi;
    F(PHI, k) = dphi;
  }
  F(XD, PHI) = -v * sn;
  F(YD, PHI) = v * cn;
  F(X, X) = F(Y, Y) = F(PHI, PHI) = 1;
  F(X, PHI) = -v * dt * sm;
  F(Y, PHI) = v * dt * cm;

  x_(XD) = v * cn;
  x_(YD) = v * sn;
  x_(PD) = w;
  x_(X) += v * dt * cm;
  x_(Y) += v * dt * sm;
  x_(PHI) = wrapAngle(phin);

  const int nl = n_ - kRobotStates;
  const Eigen::Matrix<double, 8, 8> Prr = P_.topLeftCorner<8, 8>();
  P_.topLeftCorner<8, 8>().noalias() = F * Prr * F.transpose();
  if (nl > 0) {
    Eigen::Matrix<double, 8, Eigen::Dynamic, 0, 8, 2 * kMaxLandmarks> Prl = P_.topRightCorner(8, nl);
    P_.topRightCorner(8, nl).noalias() = F.lazyProduct(Prl);  // 8 x 8 times 8 x nl: no GEMM blocking
    P_.bottomLeftCorner(nl, 8) = P_.topRightCorner(8, nl).transpose();
  }
  const double qw = cfg_.wheelAccelSigma * cfg_.wheelAccelSigma * dt;
  const double qv = std::pow(cfg_.slipSigma * v, 2) * dt;
  const double qa = std::pow(cfg_.slipSigma * w, 2) * dt;
  P_(WR, WR) += qw;
  P_(WL, WL) += qw;
  P_(X, X) += qv + 1e-10 * dt;
  P_(Y, Y) += qv + 1e-10 * dt;
  P_(PHI, PHI) += qa + 1e-10 * dt;
}

// Joseph form for any gain K: P <- P - K A^T - C K^T with A = P H^T, C = A - K S. It is
// algebraically (I-KH)P(I-KH)^T + K R K^T, costs one rank-2m update and needs no n x n temporary.
void Ekf::scalarUpdate(int i, double z, double r) {
  const double s = P_(i, i) + r;
  const double nu = z - x_(i);
  symCol(i, col_.data());
  A_.col(0) = col_.head(n_);
  K_.col(0) = A_.col(0) / s;
  C_.col(0) = A_.col(0) - K_.col(0) * s;
  x_.noalias() += K_.col(0) * nu;
  josephLower(P_.data(), static_cast<int>(P_.outerStride()), n_, 1, K_.data(), A_.data(), C_.data(),
               static_cast<int>(K_.outerStride()));
  x_(PHI) = wrapAngle(x_(PHI));
}

void Ekf::updateWheels(double omegaRight, double omegaLeft) {
  const double r = cfg_.odoSigma * cfg_.odoSigma;
  scalarUpdate(WR, omegaRight, r);
  scalarUpdate(WL, omegaLeft, r);
  mirror();
}

void Ekf::updateGyro(double rate) {
  scalarUpdate(PD, rate, cfg_.gyroSigma * cfg_.gyroSigma);
  mirror();
}

void Ekf::observe(int l, const ScannerMount& m, double& range, double& bearing, double (*h)[5]) const {
  const double phi = x_(PHI), c = std::cos(phi), s = std::sin(phi);
  const double sx = x_(X) + c * m.x - s * m.y, sy = x_(Y) + s * m.x + c * m.y;
  const double dsx = -s * m.x - c * m.y, dsy = c * m.x - s * m.y;  // d(scanner)/dphi
  const double dx = x_(kRobotStates + 2 * l) - sx, dy = x_(kRobotStates + 2 * l + 1) - sy;
  const double q = dx * dx + dy * dy, rho = std::sqrt(q);
  range = rho;
  bearing = wrapAngle(std::atan2(dy, dx) - phi - m.theta);
  h[0][0] = -dx / rho;
  h[0][1] = -dy / rho;
  h[0][2] = -(dx * dsx + dy * dsy) / rho;
  h[0][3] = dx / rho;
  h[0][4] = dy / rho;
  h[1][0] = dy / q;
  h[1][1] = -dx / q;
  h[1][2] = (dy * dsx - dx * dsy) / q - 1;
  h[1][3] = -dy / q;
  h[1][4] = dx / q;
}

void Ekf::applyUpdate(const int* idx, const double (*h)[5], const double* nu, const Eigen::Matrix2d& R) {
  // A = P H^T touches only the five columns of idx.
  A_.setZero();
  for (int k = 0; k < 5; ++k) {
    symCol(idx[k], col_.data());
    A_.col(0) += col_.head(n_) * h[0][k];
    A_.col(1) += col_.head(n_) * h[1][k];
  }
  Eigen::Matrix2d S = R;
  for (int k = 0; k < 5; ++k) {
    S(0, 0) += h[0][k] * A_(idx[k], 0);
    S(0, 1) += h[0][k] * A_(idx[k], 1);
    S(1, 0) += h[1][k] * A_(idx[k], 0);
    S(1, 1) += h[1][k] * A_(idx[k], 1);
  }
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::Matrix2d Si = S.inverse();
  K_.noalias() = A_ * Si;
  C_ = A_;
  C_.noalias() -= K_ * S;
  x_.noalias() += K_ * Eigen::Vector2d(nu[0], nu[1]);
  josephLower(P_.data(), static_cast<int>(P_.outerStride()), n_, 2, K_.data(), A_.data(), C_.data(),
               static_cast<int>(K_.outerStride()));
  x_(PHI) = wrapAngle(x_(PHI));
}

int Ekf::updateReflectors(const Detection* det, int count) {
  const int nl = (n_ - kRobotStates) / 2;
  used_.head(nl).setZero();
  Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
  R(0, 0) = cfg_.rangeSigma * cfg_.rangeSigma;
  R(1, 1) = cfg_.bearingSigma * cfg_.bearingSigma;
  int accepted = 0;
  for (int d = 0; d < count; ++d) {
    const ScannerMount& m = cfg_.scanners[det[d].scanner & 1];
    // Where the detection puts the reflector in the map: a cheap pre-filter before Mahalanobis.
    const double phi = x_(PHI), c = std::cos(phi), s = std::sin(phi);
    const double a = phi + m.theta + det[d].bearing;
    const double wx = x_(X) + c * m.x - s * m.y + det[d].range * std::cos(a);
    const double wy = x_(Y) + s * m.x + c * m.y + det[d].range * std::sin(a);
    int best = -1;
    double bestD2 = cfg_.gate;
    double bestNu[2] = {0, 0}, bestH[2][5] = {};
    for (int l = 0; l < nl; ++l) {
      if (used_(l) != 0) continue;
      const double ex = x_(kRobotStates + 2 * l) - wx, ey = x_(kRobotStates + 2 * l + 1) - wy;
      if (ex * ex + ey * ey > 0.25) continue;
      double range = 0, bearing = 0, h[2][5];
      observe(l, m, range, bearing, h);
      const int idx[5] = {X, Y, PHI, kRobotStates + 2 * l, kRobotStates + 2 * l + 1};
      Eigen::Matrix2d S = R;
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          for (int p = 0; p < 5; ++p)
            for (int q = 0; q < 5; ++q) S(i, j) += h[i][p] * P_(std::max(idx[p], idx[q]), std::min(idx[p], idx[q])) * h[j][q];
      const Eigen::Vector2d nu(det[d].range - range, wrapAngle(det[d].bearing - bearing));
      const double d2 = nu.dot(S.inverse() * nu);
      if (d2 < bestD2) {
        bestD2 = d2;
        best = l;
        bestNu[0] = nu(0);
        bestNu[1] = nu(1);
        for (int i = 0; i < 2; ++i)
          for (int p = 0; p < 5; ++p) bestH[i][p] = h[i][p];
      }
    }
    if (best < 0) {
      ++rejected_;
      continue;
    }
    used_(best) = 1;
    const int idx[5] = {X, Y, PHI, kRobotStates + 2 * best, kRobotStates + 2 * best + 1};
    applyUpdate(idx, bestH, bestNu, R);
    ++accepted;
  }
  mirror();  // P exactly symmetric again
  return accepted;
}

}  // namespace labseq::platform
