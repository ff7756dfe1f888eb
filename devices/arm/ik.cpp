#include "devices/arm/ik.hpp"

#include "devices/arm/transform.hpp"

#include <cmath>
#include <numbers>

namespace labseq::arm {

namespace {
constexpr double kPi = std::numbers::pi;

inline double wrap(double a) { return std::remainder(a, 2 * kPi); }

// Brings an angle into [lo, hi] by multiples of 2 pi if possible, preferring the value nearest ref.
inline bool fit(double& a, double lo, double hi, double ref) {
  a = ref + wrap(a - ref);
  if (a > hi) a -= 2 * kPi;
  if (a < lo) a += 2 * kPi;
  return a >= lo && a <= hi;
}

// ZYZ Euler angles of r = Rz(a) Ry(b) Rz(c); `flip` selects the branch with b < 0.
inline void zyz(const Eigen::Matrix3d& r, bool flip, double& a, double& b, double& c) {
  const double sb = std::hypot(r(0, 2), r(1, 2));
  b = std::atan2(sb, r(2, 2));
  a = std::atan2(r(1, 2), r(0, 2));
  c = std::atan2(r(2, 1), -r(2, 0));
  if (flip) {
    b = -b;
    a += kPi;
    c += kPi;
  }
}
}  // namespace

IkSolver::IkSolver(const ArmModel& m, IkOptions o) : model_(m), opt_(o) {}

bool IkSolver::dls(const Eigen::Isometry3d& target, Joints& q, IkResult& r) const {
  const Joints mid = 0.5 * (model_.qMax + model_.qMin);
  const Joints half = 0.5 * (model_.qMax - model_.qMin);
  Eigen::Isometry3d pose;
  Jacobian j;
  double prevErr = 1e300;
  int slow = 0;
  for (int it = 0; it < opt_.maxIterations; ++it) {
    forwardJacobian(model_, q, pose, j);
    const Vector6 e = poseError(pose, target);
    r.posErr = e.head<3>().norm();
    r.rotErr = e.tail<3>().norm();
    if (r.posErr < opt_.posTol && r.rotErr < opt_.rotTol) return true;
    const double err = e.squaredNorm();
    // Stall detection: a clamped joint or a local minimum shows as a stagnating error.
    slow = err > 0.8 * prevErr ? slow + 1 : 0;
    if (slow >= 4) return false;
    prevErr = err;
    ++r.iterations;
    // Sugihara's LM: damping = squared error + small bias; globally robust, quadratic near 0.
    const Eigen::Matrix<double, kDof, kDof> a =
        j.transpose() * j + (0.5 * err + 1e-4) * Eigen::Matrix<double, kDof, kDof>::Identity();
    Joints dq = a.ldlt().solve(j.transpose() * e);
    // Null-space bias away from limits, only inside the zone near a limit.
    Joints g = Joints::Zero();
    bool any = false;
    for (int i = 0; i < kDof; ++i) {
      const double u = (q[i] - mid[i]) / half[i];
      if (std::abs(u) > opt_.limitZone) {
        g[i] = -opt_.nullGain * (u - std::copysign(opt_.limitZone, u)) * half[i];
        any = true;
      }
    }
    if (any) {
      const Eigen::Matrix<double, 6, 6> jjt =
          j * j.transpose() + 1e-6 * Eigen::Matrix<double, 6, 6>::Identity();
      dq += g - j.transpose() * jjt.ldlt().solve(j * g);
    }
    const double big = dq.cwiseAbs().maxCoeff();
    if (big > 0.5) dq *= 0.5 / big;  // trust region: linearisation is poor for big steps
    q = (q + dq).cwiseMax(model_.qMin).cwiseMin(model_.qMax);
  }
  forwardJacobian(model_, q, pose, j);
  const Vector6 e = poseError(pose, target);
  r.posErr = e.head<3>().norm();
  r.rotErr = e.tail<3>().norm();
  return r.posErr < opt_.posTol && r.rotErr < opt_.rotTol;
}

// Closed form for the S-R-S structure of this DH table (a_i = 0, alpha = -+90 deg alternating):
//   R_03' = Rz(q1) Ry(q2) Rz(q3) (shoulder), elbow Ry(q4), R_47 = Rz(q5) Ry(q6) Rz(q7) (wrist),
//   wrist centre W = S + L1 * R_03' z + L2 * R_03' Ry(q4) z.
bool IkSolver::closedForm(const Eigen::Isometry3d& target, const Joints& seed, bool bestScope,
                           Joints& q) const {
  const double l1 = model_.dh[2].d, l2 = model_.dh[4].d, l3 = model_.dh[6].d;
  const Eigen::Matrix3d rf = target.linear() * model_.tool.linear().transpose();
  const Eigen::Vector3d pf = target.translation() - rf * model_.tool.translation();
  const Eigen::Vector3d s(0, 0, model_.dh[0].d);
  const Eigen::Vector3d xsw = pf - l3 * rf.col(2) - s;
  const double dist = xsw.norm();
  const double c4 = (dist * dist - l1 * l1 - l2 * l2) / (2 * l1 * l2);
  if (std::abs(c4) > 1.0 || dist < 1e-6) return false;
  const Eigen::Vector3d axis = xsw / dist;
  // Swivel angle of the seed: elbow position projected on the plane normal to S-W.
  const Eigen::Matrix3d rSeed = (Eigen::AngleAxisd(seed[0], Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(seed[1], Eigen::Vector3d::UnitY()))
                                     .toRotationMatrix();
  const Eigen::Vector3d elbowSeed = rSeed.col(2);
  // Joint scope: relative distance to the nearest limit; singular candidates score lowest.
  const auto scope = [this](const Joints& c) {
    Eigen::Isometry3d pose;
    Jacobian j;
    forwardJacobian(model_, c, pose, j);
    if (manipulability(j) < 2 * model_.minManipulability) return -1.0;
    const Joints rel = (c - model_.qMin).cwiseMin(model_.qMax - c).cwiseQuotient(model_.qMax - model_.qMin);
    // The nearest limit decides; the mean breaks ties (e.g. when the elbow, fixed by the
    // wrist distance, is the nearest for every swivel angle).
    return rel.minCoeff() + 0.1 * rel.mean();
  };
  double best = 1e300;
  Joints cand;
  for (int e4 = 0; e4 < 2; ++e4) {
    const double q4 = e4 == 0 ? std::acos(c4) : -std::acos(c4);
    if (q4 < model_.qMin[3] || q4 > model_.qMax[3]) continue;
    // Reference shoulder rotation with q3 = 0: rotates v = (L2 s4, 0, L1 + L2 c4) onto xsw.
    const Eigen::Vector3d v(l2 * std::sin(q4), 0, l1 + l2 * std::cos(q4));
    const Eigen::Matrix3d rRef =
        Eigen::Quaterniond::FromTwoVectors(v, xsw).toRotationMatrix();
    // Swivel of the seed relative to this reference, measured about the S-W axis.
    const Eigen::Vector3d eRef = rRef.col(2) - axis * axis.dot(rRef.col(2));
    const Eigen::Vector3d eSd = elbowSeed - axis * axis.dot(elbowSeed);
    const double psi0 = std::atan2(axis.dot(eRef.cross(eSd)), eRef.dot(eSd));
    for (int k = 0; k <= opt_.swivelSteps; ++k) {
      // 0, +d, -d, +2d, -2d, ...: the solution nearest the seed's arm plane comes first.
      const int step = (k + 1) / 2 * (k % 2 == 1 ? 1 : -1);
      const double psi = psi0 + step * 2 * kPi / opt_.swivelSteps;
      const Eigen::Matrix3d rS = Eigen::AngleAxisd(psi, axis).toRotationMatrix() * rRef;
      const Eigen::Matrix3d rWrist =
          (rS * Eigen::AngleAxisd(q4, Eigen::Vector3d::UnitY())).transpose() * rf;
      for (int sb = 0; sb < 2; ++sb) {
        double q1, q2, q3;
        zyz(rS, sb == 1, q1, q2, q3);
        if (!fit(q1, model_.qMin[0], model_.qMax[0], seed[0]) ||
            !fit(q2, model_.qMin[1], model_.qMax[1], seed[1]) ||
            !fit(q3, model_.qMin[2], model_.qMax[2], seed[2]))
          continue;
        for (int wb = 0; wb < 2; ++wb) {
          double q5, q6, q7;
          zyz(rWrist, wb == 1, q5, q6, q7);
          if (!fit(q5, model_.qMin[4], model_.qMax[4], seed[4]) ||
              !fit(q6, model_.qMin[5], model_.qMax[5], seed[5]) ||
              !fit(q7, model_.qMin[6], model_.qMax[6], seed[6]))
            continue;
          cand << q1, q2, q3, q4, q5, q6, q7;
          const double d = bestScope ? -scope(cand) : (cand - seed).squaredNorm();
          if (d < best) {
            best = d;
            q = cand;
          }
        }
      }
      // The grid walks away from the seed's swivel; once a solution exists, farther swivel
      // angles only make sense if this step gave nothing, so stop after the first hit.
      if (!bestScope && best < 1e300 && k % 2 == 0) break;
    }
  }
  return best < 1e300;
}

IkResult IkSolver::solve(const Eigen::Isometry3d& target, const Joints& seed, Joints& qOut) const {
  IkResult r;
  qOut = seed.cwiseMax(model_.qMin).cwiseMin(model_.qMax);
  if (dls(target, qOut, r)) {
    r.ok = true;
    return r;
  }
  r.usedFallback = true;
  Joints q;
  if (closedForm(target, seed, false, q)) {
    // The closed form is exact up to rounding; the DLS pass polishes and re-checks it.
    if (dls(target, q, r)) {
      qOut = q;
      r.ok = true;
    }
  }
  return r;
}

bool IkSolver::solveBestScope(const Eigen::Isometry3d& target, const Joints& seed,
                                Joints& qOut) const {
  Joints q;
  if (!closedForm(target, seed, true, q)) return false;
  IkResult r;
  if (!dls(target, q, r)) return false;
  qOut = q;
  return true;
}

}  // namespace labseq::arm
