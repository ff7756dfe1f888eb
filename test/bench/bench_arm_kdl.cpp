// Anchor comparison: Orocos KDL IK on the same PA-10 chain, the same random poses and the same
// fixed seed as bench_arm's IK figures (same RNG and seed), in the same run as labseq's solver.
// Built only when KDL is installed (Debian liborocos-kdl-dev).
#include "devices/arm/ik.hpp"
#include "devices/arm/transform.hpp"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverposRecursive.hpp>
#include <kdl/chainiksolverposLma.hpp>
#include <kdl/chainiksolverposNrJl.hpp>
#include <kdl/chainiksolvervelPinv.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

using namespace labseq::arm;
using Clock = std::chrono::steady_clock;

namespace {

KDL::Chain makeChain(const ArmModel& m) {
  KDL::Chain c;
  for (const DhRow& r : m.dh) c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(r.a, r.alpha, r.d, r.offset)));
  const Eigen::Vector3d t = m.tool.translation();
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), KDL::Frame(KDL::Vector(t.x(), t.y(), t.z()))));
  return c;
}

KDL::Frame toKdl(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.linear();
  const Eigen::Vector3d p = t.translation();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                    KDL::Vector(p.x(), p.y(), p.z()));
}

struct Figures {
  double median, p99;
  double success, inLimits;
};

Figures measure(const ArmModel& m, const std::vector<Eigen::Isometry3d>& targets,
                const std::function<void(const Eigen::Isometry3d&, Joints&)>& solve) {
  std::vector<double> us;
  int ok = 0, lim = 0;
  for (const auto& t : targets) {
    Joints q;
    const auto t0 = Clock::now();
    solve(t, q);
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    const Vector6 e = poseError(forward(m, q), t);
    const bool inl = jointLimitMargin(m, q).margin >= -1e-12;
    lim += inl;
    ok += inl && e.head<3>().norm() <= 1e-4 && e.tail<3>().norm() <= 0.01 * std::numbers::pi / 180;
  }
  std::sort(us.begin(), us.end());
  const double n = static_cast<double>(targets.size());
  return {us[us.size() / 2], us[static_cast<size_t>(0.99 * n)], 100.0 * ok / n, 100.0 * lim / n};
}

void print(const char* name, const Figures& f) {
  std::printf("%-28s median=%8.2f us  p99=%8.2f us  success(in limits, 0.1mm/0.01deg)=%6.2f%%  in-limits=%6.2f%%\n",
              name, f.median, f.p99, f.success, f.inLimits);
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 10000;
  const ArmModel m = pa10Model();
  std::mt19937 rng(2026);  // same poses as bench_arm
  std::vector<Eigen::Isometry3d> targets;
  for (int i = 0; i < n; ++i) {
    Joints q;
    for (int k = 0; k < kDof; ++k) q[k] = std::uniform_real_distribution<>(m.qMin[k], m.qMax[k])(rng);
    targets.push_back(forward(m, q));
  }
  const KDL::Chain chain = makeChain(m);
  KDL::JntArray qmin(kDof), qmax(kDof), seed(kDof), out(kDof);
  for (int k = 0; k < kDof; ++k) {
    qmin(k) = m.qMin[k];
    qmax(k) = m.qMax[k];
    seed(k) = m.park[k];
  }
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainIkSolverVel_pinv vel(chain);
  KDL::ChainIkSolverPos_NR_JL nrJl(chain, qmin, qmax, fk, vel, 1000, 1e-7);
  KDL::ChainIkSolverPos_LMA lma(chain, 1e-7, 1000);
  const auto fromKdl = [](const KDL::JntArray& a, Joints& q) {
    for (int k = 0; k < kDof; ++k) q[k] = a(k);
  };
  const IkSolver ours(m);
  std::printf("IK comparison on %d random reachable PA-10 poses, fixed seed = park configuration\n", n);
  print("labseq IkSolver", measure(m, targets, [&](const Eigen::Isometry3d& t, Joints& q) { ours.solve(t, m.park, q); }));
  print("KDL NR_JL (1000 it, 1e-7)", measure(m, targets, [&](const Eigen::Isometry3d& t, Joints& q) {
          nrJl.CartToJnt(seed, toKdl(t), out);
          fromKdl(out, q);
        }));
  print("KDL LMA (1000 it, 1e-7)", measure(m, targets, [&](const Eigen::Isometry3d& t, Joints& q) {
          lma.CartToJnt(seed, toKdl(t), out);
          fromKdl(out, q);
        }));
  return 0;
}
